from __future__ import annotations

import ast

import pytest
import spherogram
from hypothesis import given, settings
from hypothesis import strategies as st

from knotloom import Code, KnotInputError, read_knot
from knotloom.knots import table
from knotloom.knots.code import same_diagram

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


@st.composite
def gauss_codes(draw: st.DrawFn) -> list[int]:
    k = draw(st.integers(1, 14))
    entries = [(lab, sign) for lab in range(1, k + 1) for sign in (1, -1)]
    order = draw(st.permutations(entries))
    return [lab * sign for lab, sign in order]


def _corrupt(draw: st.DrawFn, tokens: list[str]) -> list[str]:
    tokens = list(tokens)
    for _ in range(draw(st.integers(0, 3))):
        action = draw(st.sampled_from(["drop", "dup", "swap", "junk", "flip"]))
        if not tokens:
            break
        i = draw(st.integers(0, len(tokens) - 1))
        if action == "drop":
            del tokens[i]
        elif action == "dup":
            tokens.insert(i, tokens[i])
        elif action == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif action == "junk":
            tokens[i] = draw(st.sampled_from(["x", "+", "--", "1^^+", "0", "[", "]", "é", "2.5"]))
        else:
            tokens[i] = tokens[i].translate(str.maketrans("+-", "-+"))
    return tokens


@st.composite
def knot_texts(draw: st.DrawFn) -> str:
    signed = draw(gauss_codes())
    style = draw(st.sampled_from(["paper", "list", "signed", "dt", "pd", "name"]))
    if style == "paper":
        tokens = [f"{abs(x)}{'+' if x > 0 else '-'}" for x in signed]
        return " ".join(_corrupt(draw, tokens))
    if style == "list":
        return "[" + ", ".join(_corrupt(draw, [str(x) for x in signed])) + "]"
    if style == "signed":
        hand = {abs(x): draw(st.sampled_from("+-")) for x in signed}
        tokens = [f"{'O' if x > 0 else 'U'}{abs(x)}{hand[abs(x)]}" for x in signed]
        return " ".join(_corrupt(draw, tokens))
    knot = draw(st.sampled_from(table.knots()[:400]))
    if style == "name":
        return draw(st.sampled_from([knot.name, knot.name + "x", "K" + knot.dt_name, knot.dt_name]))
    text = knot.dt if style == "dt" else knot.pd
    return style + ":" + ",".join(_corrupt(draw, text.split(",")))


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
