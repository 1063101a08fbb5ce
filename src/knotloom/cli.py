"""The ``knotloom`` command: a thin shell around the library's stages.

Bad input is one line on stderr and exit status 2; nothing is written then.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from knotloom.errors import KnotInputError
from knotloom.files import json_text
from knotloom.weave import Weave

if TYPE_CHECKING:
    from knotloom.census import CensusRow


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv: Sequence[str] | None = None) -> int:
    parser = _build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except KnotInputError as error:
        print(f"knotloom: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="knotloom", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(required=True, metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("weave", help="warp and weft crossings, weaving sequences, re-grasps")
    p.add_argument("knot", help="a table name (8_18, K8a12, double-coin) or a Gauss, PD or DT code")
    p.add_argument(
        "--end",
        choices=("right", "left", "best"),
        default="right",
        help="the end the crossings are removed from (best: search cuts and ends)",
    )
    p.add_argument(
        "--open", action="store_true", help="the code is one open string: do not move its cut point"
    )
    p.add_argument("--json", action="store_true", help="print the knotloom.weave/1 object")
    p.set_defaults(run=_weave)

    p = sub.add_parser("census", help="re-grasp measures for every knot of the table")
    p.add_argument("--max-crossings", type=int, default=13, metavar="N")
    p.add_argument("--jobs", type=int, default=1, metavar="J", help="worker processes")
    p.add_argument(
        "--out", type=Path, metavar="FILE", help="write the rows to FILE.csv or FILE.parquet"
    )
    p.set_defaults(run=_census)
    return parser


def _weave(args: argparse.Namespace) -> None:
    from knotloom.notation import read_knot
    from knotloom.weave import best_weave, weave

    code = read_knot(args.knot)
    w = best_weave(code, open_string=args.open) if args.end == "best" else weave(code, args.end)
    if args.json:
        print(json_text(w.to_json()))
    else:
        print(_weave_text(w))


def _weave_text(w: Weave) -> str:
    code, u = w.code, w.code.user
    role = {lab: "W" for lab in w.weft} | {lab: "w" for lab in w.warp} | {w.kink: "k"}
    tokens = [f"{u(lab)}{'+' if over else '-'}" for lab, over in code.entries()]
    width = max(len(t) for t in tokens)
    seq_of = {lab: i for i, s in enumerate(w.weaving_sequences, 1) for lab in s}
    title = code.name or "code"
    chirality = "chirality fixed" if code.chirality_fixed else "up to mirror image"
    lines = [
        f"{title}: {code.crossings} crossings ({chirality}), cut {w.cut}, "
        f"removed from the {w.end} end",
        "",
        "code  " + " ".join(t.rjust(width) for t in tokens),
        "role  " + " ".join(role[lab].rjust(width) for lab in code.labels),
        "      (W weft, w warp, k kink)",
        "",
        "step  crossing  sign  role  sequence",
    ]
    names = {"W": "weft", "w": "warp", "k": "kink"}
    for step, (lab, over) in enumerate(w.removal_order, 1):
        seq = str(seq_of.get(lab, ""))
        sign = "+" if over else "-"
        lines.append(f"{step:4}  {u(lab):>8}  {sign:>4}  {names[role[lab]]}  {seq:>8}")
    lines.append("")
    for i, s in enumerate(w.weaving_sequences, 1):
        lines.append(f"weaving sequence {i}: {' '.join(u(x) for x in s)}")
    if not w.weaving_sequences:
        lines.append("no weaving sequence: every crossing is warp")
    lines += [
        f"re-grasps: m = {w.regrasps}, against {w.naive_regrasps} for the naive count "
        "(one per weft crossing and per run of warp crossings, paper §3.3)",
        f"Lemma 2 (warp laid from the fixed end without re-grasp): "
        f"{'holds' if w.lemma2 else 'fails'}",
        f"Theorem 1 (no label twice in a weaving sequence): {'holds' if w.theorem1 else 'fails'}",
    ]
    for i, crossings in enumerate(w.weft_self_crossings, 1):
        if crossings:
            lines.append(
                f"sequence {i} pulls a stretch that crosses itself at "
                f"{' '.join(u(x) for x in crossings)}: one straight line cannot make it"
            )
    loops = ", ".join(f"{u(a)}-{u(b)}" for a, b in w.loops_through_loops) or "none"
    lines.append(f"loops through loops (paper §5): {loops}")
    return "\n".join(lines)


def _census(args: argparse.Namespace) -> None:
    from tqdm import tqdm

    from knotloom import census, table
    from knotloom.files import atomic_path

    out: Path | None = args.out
    if out is not None and out.suffix not in (".csv", ".parquet"):
        raise KnotInputError(f"--out {out}: the file must end in .csv or .parquet")
    if args.max_crossings < 3:
        raise KnotInputError("--max-crossings must be at least 3: the table starts at 3_1")
    if args.jobs < 1:
        raise KnotInputError("--jobs must be at least 1")
    total = sum(1 for k in table.knots() if k.crossings <= args.max_crossings)
    with tqdm(total=total, unit="knot", disable=not sys.stderr.isatty(), file=sys.stderr) as bar:
        rows = census.census(args.max_crossings, jobs=args.jobs, progress=bar.update)
    if out is not None:
        with atomic_path(out) as tmp:
            _write_rows(rows, tmp, out.suffix)
    print(_summary_text(census.summary(rows)))
    if out is not None:
        print(f"\n{len(rows)} rows written to {out}")


def _write_rows(rows: Sequence[CensusRow], path: Path, suffix: str) -> None:
    from knotloom.census import COLUMNS

    tuples = [r.as_tuple() for r in rows]
    if suffix == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        columns = {c: [t[i] for t in tuples] for i, c in enumerate(COLUMNS)}
        pq.write_table(pa.table(columns), path)
        return
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        writer.writerows(tuples)


def _summary_text(summary: list[dict[str, object]]) -> str:
    ms = sorted({m for s in summary for m in s["m_best_counts"]})  # type: ignore[attr-defined]
    head = f"{'crossings':>9} {'knots':>6} {'m right':>8} {'m best':>7} {'naive':>6}"
    head += "".join(f" {'m=' + str(m):>6}" for m in ms)
    lines = ["re-grasps by crossing number (means; then knots by best m)", head]
    for s in summary:
        counts = s["m_best_counts"]
        line = (
            f"{s['crossings']:>9} {s['knots']:>6} {s['mean_m_right']:>8.2f} "
            f"{s['mean_m_best']:>7.2f} {s['mean_naive']:>6.2f}"
        )
        line += "".join(f" {counts.get(m, 0):>6}" for m in ms)  # type: ignore[attr-defined]
        lines.append(line)
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
