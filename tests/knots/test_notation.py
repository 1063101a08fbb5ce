from __future__ import annotations

import ast
import time
from collections.abc import Callable

import pytest
import spherogram
from hypothesis import example, given, settings
from hypothesis import strategies as st

from knotloom import Code, KnotInputError, read_knot
from knotloom.errors import KnotloomError
from knotloom.knots import notation, table
from knotloom.knots.code import same_diagram
from knotloom.knots.notation import _numbered, _parse_brackets, from_gauss
from strategies import UNICODE_DIGITS, gauss_codes, hostile_texts, knot_texts, trees

TREFOIL = ((1, 2, 3, 1, 2, 3), (True, False, True, False, True, False))


@pytest.mark.parametrize(
    "text",
    [
        "1+ 2- 3+ 1- 2+ 3-",
        "1^+, 2^-, 3^+, 1^-, 2^+, 3^-",
        "{1^{+}, 2^{-}, 3^{+}, 1^{-}, 2^{+}, 3^{-}}",
        "1+2-3+1-2+3-",
        "1\u207a 2\u207b 3\u207a 1\u207b 2\u207a 3\u207b",
        "1+ 2\u2212 3+ 1\u2212 2+ 3\u2212",
        "[1, -2, 3, -1, 2, -3]",
        "gauss: 1 -2 3 -1 2 -3",
        "[4, 6, 2]",
        "DT: [(4, 6, 2)]",
        "dt: 4 6 2",
        "3_1",
        "K3a1",
        "3a_1",
        "trefoil",
        "overhand",
    ],
)
def test_every_notation_of_the_trefoil(text: str) -> None:
    code = read_knot(text)
    assert (code.labels, code.over) == TREFOIL


@pytest.mark.parametrize(
    "text", ["[[1,5,2,4],[3,1,4,6],[5,3,6,2]]", "PD[X[1,5,2,4], X[3,1,4,6], X[5,3,6,2]]"]
)
def test_pd_of_the_trefoil_is_cut_in_strand_1(text: str) -> None:
    code = read_knot(text)
    # strand 1 ends under, at X[1,5,2,4]: the code starts there; all three crossings positive
    assert code.over[0] is False
    assert same_diagram(code, read_knot("3_1"))
    assert code.handedness == (1, 1, 1)


def test_user_labels_are_kept() -> None:
    code = read_knot("7+ 3- 9+ 7- 3+ 9-")
    assert code.labels == (1, 2, 3, 1, 2, 3)
    assert code.user_labels == ("7", "3", "9")
    assert read_knot("a+ b- c+ a- b+ c-").user_labels == ("a", "b", "c")


def test_signed_gauss_fixes_chirality() -> None:
    left = read_knot("O1- U2- O3- U1- O2- U3-")
    assert (left.labels, left.over) == TREFOIL
    assert left.handedness == (-1, -1, -1)
    assert left.chirality_fixed
    assert not read_knot("1+ 2- 3+ 1- 2+ 3-").chirality_fixed


def test_names_and_aliases() -> None:
    assert read_knot("8_18").name == "8_18"
    assert read_knot("double-coin").name == "8_18"
    assert str(read_knot("double-coin")) == "1+ 2- 3+ 4- 5+ 6- 2+ 7- 4+ 8- 6+ 1- 7+ 3- 8+ 5-"
    assert read_knot("figure-eight").name == "4_1"
    assert read_knot("13n_5110").crossings == 13
    assert read_knot("K8a12").name == read_knot("8a_12").name


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty"),
        ("   ", "empty"),
        ("[]", "empty"),
        ("1+ 2- 1-", "crossing 2 appears once"),
        ("1+ 2- 1- 2+ 1+", "appears 3 times"),
        ("1+ 2+ 1- 2-  3- 3-", "under both times"),
        ("1+ x 1-", "'x' is not a crossing"),
        ("8_99", "unknown knot name '8_99': the tables searched"),
        ("dubble-coin", "did you mean double-coin"),
        ("0_1", "unknot"),
        ("[[1, -2], [2, -1]]", "several components"),
        ("{1+ 2-}, {1- 2+}", "several components"),
        ("[[1,3,2,4],[3,1,4,2]]", "several components"),
        ("[[1,2,3,4],[5,6,7,8]]", "malformed PD code"),
        ("[[1,6,2,4],[3,1,4,5],[5,3,6,2]]", "not consecutive"),
        ("[[1,5,2,4],[3,1,4,6],[5,3,6,2],[7,8,7,8]]", "several components"),
        ("pd: [[1,5,2]]", "malformed PD code"),
        ("dt: [4, 6, 6]", "malformed DT code"),
        ("dt: [4, 6, 8]", "malformed DT code"),
        ("dt: [a, 2]", "not an integer"),
        ("O1- U2+ O3- U1- O2- U3-", "both signs"),
        ("1+ 2- 3+ 1- 2+ 3-]", "unbalanced"),
        ("[1+ 2- 3+ 1- 2+ 3-", "unbalanced"),
        ("[1, 0, -1]", "label 0"),
    ],
)
def test_bad_input_is_one_clear_line(text: str, message: str) -> None:
    with pytest.raises(KnotInputError, match=message) as error:
        read_knot(text)
    assert "\n" not in str(error.value)


def test_pd_gives_knotinfo_gauss_and_spherogram_signs(sample: list[table.TableKnot]) -> None:
    for knot in sample:
        from_pd = read_knot("pd:" + knot.pd)
        assert same_diagram(from_pd, read_knot(knot.name), mirror=True), knot.name
        link = spherogram.Link(ast.literal_eval(knot.pd))
        signs = [link.crossings[int(u) - 1].sign for u in from_pd.user_labels]
        assert list(from_pd.handedness or ()) == signs, knot.name


def test_dt_agrees_with_spherogram(sample: list[table.TableKnot]) -> None:
    for knot in sample[::5]:
        from_dt = read_knot("dt:" + knot.dt)
        link = spherogram.Link("DT: " + knot.dt)
        pd = [list(c) for c in link.PD_code()]
        assert same_diagram(from_dt, read_knot("pd:" + str(pd)), mirror=True), knot.name


# --- property tests: random and corrupted codes never crash the reader -----------------


@settings(max_examples=400, deadline=None)
@given(knot_texts())
def test_any_text_gives_a_code_or_one_clear_error(text: str) -> None:
    try:
        code = read_knot(text)
    except KnotInputError as error:
        assert str(error) and "\n" not in str(error)
    else:
        assert isinstance(code, Code)
        assert sorted(code.labels) == sorted(list(range(1, code.crossings + 1)) * 2)


@settings(max_examples=200, deadline=None)
@given(gauss_codes())
def test_valid_gauss_codes_round_trip(signed: list[int]) -> None:
    code = read_knot(str(signed))
    again = read_knot(str(code))
    assert (again.labels, again.over) == (code.labels, code.over)


# --- issue 14: parsers linear in their input; every malformed input one line ---------


def _answer(text: str) -> tuple[float, str]:
    """Seconds read_knot takes on ``text``, and its code or one-line error."""
    start = time.perf_counter()
    try:
        answer = str(read_knot(text))
    except KnotInputError as error:
        answer = str(error)
        assert "\n" not in answer
    return time.perf_counter() - start, answer


# generous: these took 120 s and more when a pattern backtracked; linear, they take ms
SECONDS = 5.0


def test_regex_backtracking_on_O1_plus_30_times_then_x() -> None:
    seconds, answer = _answer("O1+" * 30 + "x")
    assert seconds < SECONDS
    assert "unknown knot name" in answer


@pytest.mark.parametrize(
    "word",
    [
        "O1+" * 3333 + "x",
        "1+" * 5000 + "1",
        "1^+" * 3333 + "x",
        "a" * 10_000,
        "1" * 10_000,
        "O" * 10_000 + "+",
        "+-" * 5000,
        "X[" * 5000,
        "pd" + " " * 10_000 + "!",
        "dt:" + " " * 10_000 + ":" + " " * 10_000 + "x",
        "PD" + " " * 10_000 + ":" + " " * 10_000,
    ],
)
def test_regex_backtracking_a_word_of_ten_thousand_characters(word: str) -> None:
    seconds, answer = _answer(word)
    assert seconds < SECONDS, f"{seconds:.1f} s for {word[:20]!r}..."
    assert answer


def test_regex_backtracking_a_signed_code_without_spaces_missing_its_last_sign() -> None:
    knot = table.knot("13n_5110")
    code = read_knot(knot.name)
    signs = "+-"
    text = "".join(
        f"{'O' if o else 'U'}{lab}{signs[code.handedness[lab - 1] < 0]}"  # type: ignore[index]
        for lab, o in code.entries()
    )
    assert read_knot(text).crossings == 13  # the whole word is a code
    seconds, answer = _answer(text[:-1])
    assert seconds < SECONDS
    assert answer.endswith(f"its last crossing 'U{code.labels[-1]}' has no sign (+ or -)") or (
        answer.endswith(f"its last crossing 'O{code.labels[-1]}' has no sign (+ or -)")
    )


def test_a_code_of_a_hundred_thousand_crossings_is_read_in_linear_time() -> None:
    def torus(n: int) -> str:  # T(2, n)'s Gauss code
        return " ".join(f"{i % n + 1}{'+-'[i % 2]}" for i in range(2 * n))

    seconds = {}
    for n in (10_001, 100_001):
        start = time.process_time()
        assert read_knot(torus(n)).crossings == n
        seconds[n] = time.process_time() - start
    assert seconds[100_001] < 40 * max(seconds[10_001], 0.01)  # 10x the input, not 100x


@pytest.mark.parametrize(
    "text",
    [
        "\u00b9+ \u00b2- \u00b3+ \u00b9- \u00b2+ \u00b3-",
        "1+ \u00b211- 1- \u00b211+",
        "\u00b211",
        "[\u0661, -\u0662, \u0663, -\u0661, \u0662, -\u0663]",
        "O\u0661+ U\u0661+",
        "dt: [\u0664, 6, 2]",
        "pd: [[\u0661,5,2,4],[3,1,4,6],[5,3,6,2]]",
        "\uff11+ \uff11-",
    ],
)
def test_unicode_digits_in_a_code_are_one_clear_line(text: str) -> None:
    with pytest.raises(KnotInputError, match=r"is not a digit 0-9|unknown knot name") as error:
        read_knot(text)
    assert "\n" not in str(error.value)


def test_unicode_digits_are_never_read_as_ascii() -> None:
    # int() reads Arabic-Indic digits; a code using them must not become 1 and 2
    for digits in UNICODE_DIGITS:
        with pytest.raises(KnotInputError):
            read_knot(f"{digits[0]}+ {digits[1]}- {digits[0]}- {digits[1]}+")
    with pytest.raises(KnotInputError):
        read_knot("K14a\u0661")  # K14a1 is in the tables: the Unicode 1 is not a 1


@pytest.mark.parametrize(
    "text",
    [
        f"{'1' * 5000}+ 2- {'1' * 5000}- 2+",
        f"[{'1' * 5000}, -2, -{'1' * 5000}, 2]",
        f"O{'1' * 5000}+ U{'1' * 5000}+",
        f"pd: [[1,5,2,4],[3,1,4,6],[5,3,6,{'2' * 5000}]]",
        f"dt: [4, 6, {'2' * 5000}]",
        "1234567890+ 2- 1234567890- 2+",
        "abcdefghij+ b- abcdefghij- b+",
    ],
)
def test_a_label_of_5000_digits_in_every_notation_says_the_limit(text: str) -> None:
    with pytest.raises(KnotInputError, match=f"at most {notation.MAX_LABEL}") as error:
        read_knot(text)
    message = str(error.value)
    assert "\n" not in message and len(message) < 200


def test_the_largest_label_is_read() -> None:
    top = "9" * notation.MAX_LABEL
    assert read_knot(f"{top}+ 1- {top}- 1+").user_labels == (top, "1")


def test_a_label_of_5000_digits_given_as_an_int() -> None:
    with pytest.raises(KnotInputError, match="at most 9 digits"):
        notation.from_pd([(1, 5, 2, 10**5000), (3, 1, 4, 6), (5, 3, 6, 2)])
    with pytest.raises(KnotInputError, match="at most 9 digits"):
        notation.from_gauss(["1+", 10**5000])


@pytest.mark.parametrize(
    "text",
    [
        "1+ 2- 01- 2+",
        "1+ 01- 1- 01+",
        "[1, -2, -01, 2]",
        "[01, -2, -1, 2]",
        "O1+ U2+ U01+ O2+",
        "pd: [[1,5,2,4],[3,01,4,6],[5,3,6,2]]",
        "0+ 00-",
    ],
)
def test_merged_labels_1_and_01_are_refused(text: str) -> None:
    with pytest.raises(KnotInputError, match="would be one crossing: write each label one way"):
        read_knot(text)


def test_labels_spelt_one_way_with_a_leading_zero_are_read() -> None:
    code = read_knot("01+ 02- 03+ 01- 02+ 03-")
    assert code.user_labels == ("1", "2", "3")
    assert read_knot("10+ 2- 10- 2+").user_labels == ("10", "2")  # a zero inside is no spelling


@pytest.mark.parametrize("depth", [17, 400, 5000, 100_000])
def test_a_pd_element_nested_400_deep(depth: int) -> None:
    text = "pd: [[1,5,2,4], " + "[" * depth + "1" + "]" * depth + "]"
    with pytest.raises(KnotInputError, match=f"nested more than {notation.MAX_NESTING} deep"):
        read_knot(text)
    deep: list[object] = [1]
    for _ in range(depth):
        deep = [deep]
    with pytest.raises(KnotInputError, match="malformed PD code"):
        notation.from_pd([[1, 5, 2, 4], deep])  # a Python list, parsed by no one


def test_brackets_up_to_the_limit_are_read() -> None:
    depth = notation.MAX_NESTING
    assert read_knot("[" * depth + "1+ 2- 1- 2+" + "]" * depth).crossings == 2


def test_from_functions_take_text_too() -> None:
    trefoil = read_knot("3_1")
    assert same_diagram(notation.from_gauss("1+ 2- 3+ 1- 2+ 3-"), trefoil)
    assert same_diagram(notation.from_dt("4 6 2"), trefoil, mirror=True)
    assert same_diagram(
        notation.from_pd("PD[X[1,5,2,4],X[3,1,4,6],X[5,3,6,2]]"), trefoil, mirror=True
    )


@settings(max_examples=300, deadline=None)
@given(hostile_texts())
def test_every_entry_point_turns_a_hostile_code_into_the_packages_error(text: str) -> None:
    for read in (read_knot, notation.from_gauss, notation.from_pd, notation.from_dt):
        try:
            code = read(text)
        except KnotloomError as error:
            assert str(error) and "\n" not in str(error) and len(str(error)) < 400
        else:
            assert isinstance(code, Code)


@settings(max_examples=200, deadline=None)
@given(trees(), st.sampled_from(["from_gauss", "from_pd", "from_dt", "from_name"]))
def test_every_from_function_turns_a_malformed_tree_into_the_packages_error(
    tree: object, name: str
) -> None:
    try:
        code = getattr(notation, name)(tree)
    except KnotloomError as error:
        assert str(error) and "\n" not in str(error) and len(str(error)) < 400
    else:
        assert isinstance(code, Code)


@pytest.mark.parametrize(
    "tree",
    [[[(None, "«\nîg")]], [([13, "Ç4", "X\n", 13, 9, 4],)], [[(17, ""), (-1, "Ó\n\x91")]]],
)
def test_a_pd_element_with_a_newline_in_it_is_refused_in_one_line(tree: object) -> None:
    # found by benchmarks/fuzz.py: the message quoted the element as it was
    with pytest.raises(KnotInputError) as caught:
        notation.from_pd(tree)  # type: ignore[arg-type]
    assert "\n" not in str(caught.value)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.text("0123456789", min_size=0, max_size=11),
            st.sampled_from(["+", "-", "", "^+", "+1"]),
            st.sampled_from([" ", ",", ", ", "\t", "\n", ";", "\x1c", ""]),
        ),
        min_size=0,
        max_size=12,
    ),
    st.booleans(),
)
@example([("01", "+", " "), ("01", "-", " ")], False)
@example([("01", "+", " "), ("1", "-", " ")], False)
@example([("1", "+", ""), ("2", "-", " "), ("1", "-", ""), ("2", "+", "")], False)
@example([("1234567890", "+", " ")], True)
def test_numbers_with_signs_read_at_array_speed_as_the_general_reading_reads_them(
    words: list[tuple[str, str, str]], twice: bool
) -> None:
    """The fast reading of ``1+ 2- ...`` gives the general reading's code, or
    leaves the text to it (None); it never gives another code."""
    if twice:  # a well-formed code: each label once over, once under
        words = [(w, "+", sep) for w, _, sep in words] + [(w, "-", " ") for w, _, _ in words]
    text = "".join(w + sign + sep for w, sign, sep in words)
    fast = _outcome(lambda: _numbered(text))
    assert fast is None or fast == _outcome(lambda: from_gauss(_parse_brackets(text)))


def _outcome(read: Callable[[], Code | None]) -> Code | str | None:
    try:
        return read()
    except KnotInputError as error:
        return str(error)
