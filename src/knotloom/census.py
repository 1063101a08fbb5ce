"""Census: WEAVE over a whole knot table, every cut point and both ends.

The kernel works on all codes of one crossing number at once. For cut r and
the right end, the passage at position p (of the code as given) is where its
crossing is removed exactly when it comes after its partner in the cut code,
that is ``(p - r) mod n > (partner(p) - r) mod n``; reading those passages from
the end gives the removal order, so one pass over the code per cut, as in
:func:`knotloom.knots.weave.removal_order`, done as array operations.

>>> rows = census(max_crossings=4)
>>> [(r.name, r.m_right, r.m_left, r.m_best, r.best_cut, r.best_end) for r in rows]
[('3_1', 1, 1, 1, 0, 'right'), ('4_1', 1, 1, 1, 1, 'right')]
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import random
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict, TypeVar, overload

import numpy as np

from knotloom.batch import Engine, Parts, run
from knotloom.knots import table
from knotloom.knots.notation import read_knot
from knotloom.knots.weave import ENDS
from knotloom.planning.pipeline import plan
from knotloom.planning.untangle import untangle
from knotloom.robots.bodkin import no_bodkin

__all__ = [
    "COLUMNS",
    "PLAN_COLUMNS",
    "SIM_COLUMNS",
    "CensusRow",
    "PlanRow",
    "SimRow",
    "Summary",
    "census",
    "census_rows",
    "measure",
    "plan_rows",
    "plan_summary",
    "sample",
    "signed_codes",
    "sim_rows",
    "summary",
]

COLUMNS = (
    "name",
    "crossings",
    "m_right",
    "m_left",
    "m_best",
    "best_cut",
    "best_end",
    "naive_regrasps",
    "realisable_m",
    "raised_warp",
)


@dataclass(frozen=True)
class CensusRow:
    """One knot's re-grasp measures.

    ``m_right`` and ``m_left`` are m for the code as the table gives it;
    ``m_best`` is the fewest over all cuts and ends (ties broken as in
    :func:`knotloom.knots.weave.best_weave`), found at ``best_cut`` from ``best_end``;
    ``naive_regrasps`` is paper §3.3's count for that same cut and end.
    ``realisable_m`` is what a plan can realise
    (:func:`~knotloom.knots.realisable.realisable`'s m_plan): m of the first
    candidate, and ``raised_warp`` the strands its warp raises to pass the tip
    under, laid over first (``census --plan``'s ``m_plan`` and ``regrasps`` are
    the plan's own).
    """

    name: str
    crossings: int
    m_right: int
    m_left: int
    m_best: int
    best_cut: int
    best_end: str
    naive_regrasps: int
    realisable_m: int
    raised_warp: int

    def as_tuple(self) -> tuple[object, ...]:
        return tuple(getattr(self, c) for c in COLUMNS)


def signed_codes(knots: Sequence[table.TableKnot]) -> list[list[int]]:
    """KnotInfo's Gauss codes as signed integer lists (positive: over)."""
    return [json.loads(k.gauss) for k in knots]


def measure(codes: np.ndarray) -> dict[str, np.ndarray]:
    """WEAVE measures for N codes of one length n = 2k, every cut and both ends.

    ``codes`` is an (N, n) array of signed labels. Returns arrays of shape
    (N, n, 2), indexed by code, cut and end (0 right, 1 left): ``m``,
    ``first`` (length of the first weaving sequence), ``naive``, ``crossed``
    (some weaving sequence pulls a stretch that crosses itself, as
    :func:`~knotloom.knots.weave.weave` finds), ``crossed_under`` (some such
    self-crossing has the tip pass under its own trail, as
    :attr:`~knotloom.knots.weave.Weave.weft_under_trail`) and ``under`` (the crossings
    whose laying passes the tip under a laid strand, as
    :func:`~knotloom.knots.realisable.passes_under` counts them).
    """
    n_codes, n = codes.shape
    k = n // 2
    over = codes > 0
    order = np.argsort(np.abs(codes), axis=1, kind="stable")
    partner = np.empty_like(order)
    rows = np.arange(n_codes)[:, None]
    partner[rows, order[:, 0::2]] = order[:, 1::2]
    partner[rows, order[:, 1::2]] = order[:, 0::2]

    cut = np.arange(n)[:, None]
    step = np.arange(n)[None, :]
    out: dict[str, list[np.ndarray]] = {
        "m": [],
        "first": [],
        "naive": [],
        "crossed": [],
        "crossed_under": [],
        "under": [],
    }
    for end in ENDS:
        # rotated position q of the j-th passage read from this end, for each cut
        q = n - 1 - step if end == "right" else step
        pos = (cut + q) % n  # (n cuts, n steps) -> position in the code as given
        partner_q = (partner[:, pos] - cut) % n
        removed = partner_q < q if end == "right" else partner_q > q
        signs = over[:, pos][removed].reshape(n_codes, n, k)
        at = np.broadcast_to(q, removed.shape)[removed].reshape(n_codes, n, k)
        partner_at = partner_q[removed].reshape(n_codes, n, k)
        for name, value in _runs(signs, at, partner_at, end).items():
            out[name].append(value)
    return {name: np.stack(v, axis=-1) for name, v in out.items()}


def _runs(
    signs: np.ndarray, at: np.ndarray, partner_at: np.ndarray, end: str
) -> dict[str, np.ndarray]:
    """m, first-sequence length, naive count, self-crossing and passes under,
    from the signs, positions and partners' positions in removal order."""
    weft = signs[..., :-1] != signs[..., 1:]
    before = np.zeros_like(weft)
    before[..., 1:] = weft[..., :-1]
    starts = weft & ~before
    warp_starts = ~weft & (before | (np.arange(weft.shape[-1]) == 0))
    run = np.cumsum(starts, axis=-1)
    # each weft step's sequence ends at the first sequence end from it on
    after = np.zeros_like(weft)
    after[..., :-1] = weft[..., 1:]
    ends = weft & ~after
    step = np.arange(weft.shape[-1])
    last = np.minimum.accumulate(np.where(ends, step, len(step))[..., ::-1], axis=-1)[..., ::-1]
    last_at = np.take_along_axis(at, np.minimum(last, len(step) - 1), axis=-1)
    beyond = partner_at[..., :-1] > last_at if end == "right" else partner_at[..., :-1] < last_at
    # drawn by the passes: every step up to the end of the first sequence
    first_end = np.where((ends & (run == 1)).any(axis=-1), (ends & (run == 1)).argmax(axis=-1), -1)
    laid = np.arange(signs.shape[-1]) > first_end[..., None]
    not_weft = np.concatenate((~weft, np.ones_like(weft[..., :1])), axis=-1)
    return {
        "m": starts.sum(axis=-1),
        "first": (weft & (run == 1)).sum(axis=-1),
        "naive": weft.sum(axis=-1) + warp_starts.sum(axis=-1),
        "crossed": (weft & beyond).any(axis=-1),
        # the weft step's own passage, the later one (the tip's), goes under
        "crossed_under": (weft & beyond & ~signs[..., :-1]).any(axis=-1),
        "under": (laid & ~signs & not_weft).sum(axis=-1),
    }


def census_rows(knots: Sequence[table.TableKnot]) -> list[CensusRow]:
    """Census rows for these knots, in their order."""
    codes = signed_codes(knots)
    rows: list[CensusRow | None] = [None] * len(knots)
    by_length: dict[int, list[int]] = {}
    for i, code in enumerate(codes):
        by_length.setdefault(len(code), []).append(i)
    for n, members in by_length.items():
        result = measure(np.array([codes[i] for i in members], dtype=np.int16))
        m, first = result["m"], result["first"]
        # lexicographic (m, -first, cut, end) as one integer per candidate
        key = ((m * (n + 1) + (n - first)) * n + np.arange(n)[:, None]) * 2 + np.arange(2)
        best = key.reshape(len(members), -1).argmin(axis=1)
        best_cut, best_end = np.divmod(best, 2)
        # the candidates' order (realisable.candidates): m, no self-crossing
        # (straight before polyline), the tip over its trail before under it,
        # fewer raised warp strands, -first, cut, end
        under = result["under"]
        first_key = (
            ((m.astype(np.int64) * 2 + result["crossed"]) * 2 + result["crossed_under"]) * (n + 1)
            + under
        ) * (n + 1)
        plan_key = ((first_key + (n - first)) * n + np.arange(n)[:, None]) * 2 + np.arange(2)
        plan_cut, plan_end = np.divmod(plan_key.reshape(len(members), -1).argmin(axis=1), 2)
        for row, i in enumerate(members):
            c, e = best_cut[row], best_end[row]
            pc, pe = plan_cut[row], plan_end[row]
            rows[i] = CensusRow(
                name=knots[i].name,
                crossings=knots[i].crossings,
                m_right=int(m[row, 0, 0]),
                m_left=int(m[row, 0, 1]),
                m_best=int(m[row, c, e]),
                best_cut=int(c),
                best_end=ENDS[e],
                naive_regrasps=int(result["naive"][row, c, e]),
                realisable_m=int(m[row, pc, pe]),
                raised_warp=int(under[row, pc, pe]),
            )
    return [r for r in rows if r is not None]


@dataclass(frozen=True)
class PlanRow:
    """One knot planned: the measures of its layout and whether it verified."""

    name: str
    m_plan: int
    straight: str  # straight weaving sequences of all, "s/m"
    straight_3d: str  # weft lines straight in 3D of the weft lines laid, "s/l"
    segments: int
    bends: int
    bound: int
    grid_w: int
    grid_h: int
    length_mm: float
    min_clearance_mm: float
    rods: int
    supports: int
    regrasps: int  # of the motion plan
    plan_naive_regrasps: int  # paper §3.3's count for the plan's cut and end
    one_by_one_regrasps: int
    gripper_clear: bool
    knot_match: bool
    gauss_match: bool
    chirality: str
    verified: bool  # every curve of the plan (polyline, wrapped, per-pass) verifies
    no_bodkin: str  # why an arm's bodkin cannot make the first weft pass ("": it can)
    plan_seconds: float
    error: str = ""

    @property
    def all_straight(self) -> bool:
        done, total = self.straight.split("/") if self.straight else ("0", "1")
        return done == total

    def as_tuple(self) -> tuple[object, ...]:
        return tuple(getattr(self, c) for c in PLAN_COLUMNS)

    @classmethod
    def failed(cls, knot: table.TableKnot, error: Exception, seconds: float) -> PlanRow:
        """The row of a knot whose plan raised: every measure empty (0, false or
        ""), built from the fields so that a new column cannot break it."""
        empty: dict[str, Any] = {"int": 0, "float": 0.0, "bool": False, "str": ""}
        values = {f.name: empty[str(f.type)] for f in dataclasses.fields(cls)}
        values.update(
            name=knot.name,
            bound=3 * knot.crossings - 2,
            plan_seconds=seconds,
            error=f"{type(error).__name__}: {error}",
        )
        return cls(**values)


PLAN_COLUMNS = tuple(f.name for f in dataclasses.fields(PlanRow) if f.name != "name")


def plan_rows(knots: Sequence[table.TableKnot], hold_downs: bool = False) -> list[PlanRow]:
    """Plan and verify each knot (``hold_downs``: as ``plan --hold-downs``); a
    failure is recorded in its row, not raised."""
    rows = []
    for knot in knots:
        start = time.perf_counter()
        try:
            p = plan(read_knot(knot.name), hold_downs=hold_downs)
        except Exception as error:  # a census reports every failure and goes on
            seconds = round(time.perf_counter() - start, 4)
            rows.append(PlanRow.failed(knot, error, seconds))
            continue
        lay, v, fix, moves = p.layout, p.verification, p.fixtures, p.motion
        rows.append(
            PlanRow(
                name=knot.name,
                m_plan=p.weave.regrasps,
                straight=f"{sum(lay.straight)}/{len(lay.straight)}",
                straight_3d=f"{len(p.shape.straight_lines)}/{len(lay.weft_lines)}",
                segments=lay.segments,
                bends=lay.bends,
                bound=lay.bound,
                grid_w=lay.grid[0],
                grid_h=lay.grid[1],
                length_mm=round(lay.length_mm, 1),
                min_clearance_mm=round(lay.min_clearance_mm, 2),
                rods=fix.rods,
                supports=fix.supports,
                regrasps=moves.regrasps,
                plan_naive_regrasps=moves.naive_regrasps,
                one_by_one_regrasps=moves.one_by_one_regrasps,
                gripper_clear=moves.clear,
                knot_match=v.knot_match,
                gauss_match=bool(v.gauss_match),
                chirality=v.chirality,
                verified=p.verified,
                no_bodkin=no_bodkin(p.board_json()),
                plan_seconds=round(time.perf_counter() - start, 4),
            )
        )
    return rows


Row = TypeVar("Row")


@overload
def census(
    max_crossings: int = ...,
    jobs: int = ...,
    chunk: int = ...,
    progress: Callable[[int], object] | None = ...,
    *,
    knots: Sequence[table.TableKnot] | None = ...,
    engine: Engine = ...,
    scheduler: str | None = ...,
    parts: Path | None = ...,
) -> list[CensusRow]: ...


@overload
def census(
    max_crossings: int = ...,
    jobs: int = ...,
    chunk: int = ...,
    progress: Callable[[int], object] | None = ...,
    *,
    work: Callable[[Sequence[table.TableKnot]], list[Row]],
    knots: Sequence[table.TableKnot] | None = ...,
    engine: Engine = ...,
    scheduler: str | None = ...,
    parts: Path | None = ...,
) -> list[Row]: ...


# the overloads tie the rows' type to ``work``; a TypeVar cannot default to census_rows
def census(
    max_crossings: int = 13,
    jobs: int = 1,
    chunk: int = 1000,
    progress: Callable[[int], object] | None = None,
    work: Callable[[Sequence[table.TableKnot]], list[Any]] = census_rows,
    knots: Sequence[table.TableKnot] | None = None,
    engine: Engine = "process",
    scheduler: str | None = None,
    parts: Path | None = None,
) -> list[Any]:
    """``work`` (census rows by default) for ``knots``, by default every table
    knot up to ``max_crossings``, in table order.

    Chunks of ``chunk`` knots run on ``engine`` with ``jobs`` workers (see
    :mod:`knotloom.batch`); ``progress`` is called with the number of knots
    each finished chunk held. With ``parts``, a directory, every finished chunk
    is kept there, and a census run again with the same knots and work resumes
    from them.
    """
    knots = table.knots(max_crossings) if knots is None else knots
    chunks = [knots[i : i + chunk] for i in range(0, len(knots), chunk)]
    kept = None
    if parts is not None:
        inner = getattr(work, "func", work)  # a functools.partial, as sim_rows is given
        batch = {
            "work": inner.__name__,
            "options": dict(getattr(work, "keywords", {})),
            "knots": len(knots),
            "names": hashlib.sha256(" ".join(k.name for k in knots).encode()).hexdigest(),
            "chunk": chunk,
        }
        parts.mkdir(parents=True, exist_ok=True)
        kept = Parts(parts, batch, _ROWS[inner.__name__])
    return run(work, chunks, engine, jobs, kept, progress, scheduler)


def sample(
    max_crossings: int = 13, min_crossings: int = 3, size: int | None = None, seed: int = 0
) -> tuple[table.TableKnot, ...]:
    """The table knots of ``min_crossings`` to ``max_crossings`` crossings, or a
    seeded random ``size`` of them, in table order.

    >>> [k.name for k in sample(8, 8, size=3, seed=1)]
    ['8_3', '8_5', '8_19']
    """
    knots = [k for k in table.knots(max_crossings) if k.crossings >= min_crossings]
    if size is None or size >= len(knots):
        return tuple(knots)
    chosen = sorted(random.Random(seed).sample(range(len(knots)), size))
    return tuple(knots[i] for i in chosen)


def plan_summary(rows: Sequence[PlanRow], weaves: Sequence[CensusRow]) -> list[dict[str, object]]:
    """Per crossing number: knots planned and verified, mean re-grasps (WEAVE's
    best m from ``weaves``, the plan's m and its re-grasps) and knots whose plan
    re-grasps only best m times, mean segments against 3k - 2, knots over the
    bound, knots with every weaving sequence straight, and the median plan time."""
    crossings = {r.name: r.crossings for r in weaves}
    best = {r.name: r.m_best for r in weaves}
    out: list[dict[str, object]] = []
    for k in sorted({crossings[r.name] for r in rows}):
        group = [r for r in rows if crossings[r.name] == k]
        ok = [r for r in group if not r.error]
        out.append(
            {
                "crossings": k,
                "knots": len(group),
                "verified": sum(1 for r in ok if r.verified),
                "gripper_clear": sum(1 for r in ok if r.gripper_clear),
                "rods_per_crossing": float(np.mean([r.rods / k for r in ok])) if ok else 0.0,
                "mean_m_best": float(np.mean([best[r.name] for r in ok])) if ok else 0.0,
                "mean_m_plan": float(np.mean([r.m_plan for r in ok])) if ok else 0.0,
                "mean_regrasps": float(np.mean([r.regrasps for r in ok])) if ok else 0.0,
                "at_best_m": sum(1 for r in ok if r.regrasps == best[r.name]),
                "mean_one_by_one": float(np.mean([r.one_by_one_regrasps for r in ok]))
                if ok
                else 0.0,
                "mean_naive": float(np.mean([r.plan_naive_regrasps for r in ok])) if ok else 0.0,
                "mean_segments": float(np.mean([r.segments for r in ok])) if ok else 0.0,
                "bound": 3 * k - 2,
                "over_bound": sum(1 for r in ok if r.segments > r.bound),
                "all_straight": sum(1 for r in ok if r.all_straight),
                "median_ms": float(np.median([r.plan_seconds for r in group]) * 1000),
            }
        )
    return out


class Summary(TypedDict):
    """One crossing number of the census: its knots, mean m from the right end
    and at the best cut, what a plan can realise (m_plan, the warp strands it
    raises, and the knots whose m_plan is best m), the mean naive count, and
    knots by their best m."""

    crossings: int
    knots: int
    mean_m_right: float
    mean_m_best: float
    mean_m_plan: float
    mean_raised_warp: float
    at_best_m: int
    mean_naive: float
    m_best_counts: dict[int, int]


def summary(rows: Sequence[CensusRow]) -> list[Summary]:
    """Per crossing number: knots, mean m (right end, best, a plan's), raised
    warp strands and the naive count, the knots a plan re-grasps for only best
    m times, and how many knots need each best m."""
    out: list[Summary] = []
    for k in sorted({r.crossings for r in rows}):
        group = [r for r in rows if r.crossings == k]
        counts: dict[int, int] = {}
        for r in group:
            counts[r.m_best] = counts.get(r.m_best, 0) + 1
        out.append(
            {
                "crossings": k,
                "knots": len(group),
                "mean_m_right": float(np.mean([r.m_right for r in group])),
                "mean_m_best": float(np.mean([r.m_best for r in group])),
                "mean_m_plan": float(np.mean([r.realisable_m for r in group])),
                "mean_raised_warp": float(np.mean([r.raised_warp for r in group])),
                "at_best_m": sum(1 for r in group if r.realisable_m == r.m_best),
                "mean_naive": float(np.mean([r.naive_regrasps for r in group])),
                "m_best_counts": dict(sorted(counts.items())),
            }
        )
    return out


@dataclass(frozen=True)
class SimRow:
    """One knot of a simulation batch: who held the string (``none``: the
    mocap hands), both runs' verdicts, failures, figures and grasps
    (executed of planned), and ``tie_at_pass``: at each crossing a weft pass
    makes, the simulated separation when the tip passed it, the planned one
    and which way the weft goes, ``label=at/planned/under`` (or ``/over``) in
    mm, space-separated (``label=-/planned/...`` where the tip never passed
    it; empty when the tie did not run)."""

    name: str
    robot: str
    tie_success: bool
    tie_failure: str
    tie_overlap_mm: float
    tie_grasps: str
    untangle_success: bool
    untangle_failure: str
    untangle_overlap_mm: float
    untangle_grasps: str
    sim_seconds: float
    wall_seconds: float
    tie_at_pass: str = ""


SIM_COLUMNS = tuple(f.name for f in dataclasses.fields(SimRow))


def _run_figures(run: Any) -> tuple[bool, str, float, str, float, float]:
    """A run's success, failure, overlap, grasps, simulated and wall seconds;
    ``run`` is a :class:`~knotloom.sim.run.Simulation` or the error it raised."""
    if isinstance(run, str):
        return False, run, 0.0, "", 0.0, 0.0
    grasps = f"{run.regrasps_executed}/{run.regrasps_planned}"
    overlap = round(run.max_overlap_mm, 3)
    return run.success, run.failure or "", overlap, grasps, run.sim_time_s, run.wall_time_s


def _at_pass(run: Any, plan_json: Mapping[str, Any]) -> str:
    """The :attr:`SimRow.tie_at_pass` text of a tying run: the weft crossings of
    the plan's passes, pass by pass, each pass's in removal order."""
    woven = [c for p in plan_json["phases"] if p["kind"] == "weave" for c in p["crossings"]]
    # each crossing is removed at the tip's passage: its sign is the weft's
    removed = plan_json["weave"]["removal_order"]
    side = {str(label): "over" if sign == "+" else "under" for label, sign in removed}
    gaps = {str(c.label): c for c in run.crossings}
    cells = []
    for label in woven:
        c = gaps.get(str(label))
        if c is None:
            continue
        at = "-" if c.at_pass_mm is None else f"{c.at_pass_mm:.2f}"
        cells.append(f"{label}={at}/{c.planned_mm:.2f}/{side[str(label)]}")
    return " ".join(cells)


def sim_rows(knots: Sequence[Any], robot: str = "none", hold_downs: bool = False) -> list[SimRow]:
    """Plan each table knot (``hold_downs``: as ``plan --hold-downs``), then tie
    it and untangle it in simulation, from the plan's own JSON objects (the
    files a robot would read), with the mocap hands or ``robot``'s arms
    (placed as ``knotloom trajectory`` places them)."""
    from knotloom.sim.run import simulate  # MuJoCo: only the simulation batch needs it
    from knotloom.sim.scene import Mode, scene

    rows = []
    for knot in knots:
        try:
            p = plan(read_knot(knot.name), hold_downs=hold_downs)
            plan_json = p.to_json()
            undo_json = untangle(p.fixtures.array, diameter=p.layout.diameter).to_json()
        except Exception as error:  # one knot's failure is a row, not the end of the batch
            rows.append(SimRow(knot.name, robot, False, f"{type(error).__name__}: {error}", 0.0,
                               "", False, "", 0.0, "", 0.0, 0.0))  # fmt: skip
            continue
        runs: list[Any] = []
        for given in (None, undo_json):
            try:  # each run's failure is its own: an untangling out of reach is no failed tie
                if robot == "none":
                    mode: Mode = "tie" if given is None else "untangle"
                    runs.append(simulate(scene(plan_json, mode, given)))
                else:
                    from knotloom.sim.arms import arm_scene
                    from knotloom.sim.drive import simulate_arms

                    runs.append(simulate_arms(arm_scene(plan_json, robot, None, given)))
            except Exception as error:
                runs.append(f"{type(error).__name__}: {error}")
        tie, undo = (_run_figures(r) for r in runs)
        seconds = (round(tie[4] + undo[4], 3), round(tie[5] + undo[5], 3))
        at_pass = "" if isinstance(runs[0], str) else _at_pass(runs[0], plan_json)
        rows.append(SimRow(knot.name, robot, *tie[:4], *undo[:4], *seconds, at_pass))
    return rows


_ROWS: dict[str, type] = {"census_rows": CensusRow, "plan_rows": PlanRow, "sim_rows": SimRow}
