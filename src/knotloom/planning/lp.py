"""A sparse linear program, solved by HiGHS through ``highspy``.

Minimise ``cost · x`` subject to ``low <= sum(coef * x[var]) <= high`` for each
row and ``x >= lower``. ``highspy`` is HiGHS itself, the solver behind
``scipy.optimize.linprog(method="highs")``, without the half second that
importing ``scipy.optimize`` costs a command that answers in one.

>>> minimise([1.0, 1.0], [({0: 1.0, 1: 2.0}, 1.0, INF)], [0.0, 0.0]).tolist()
[0.0, 0.5]
>>> print(minimise([1.0], [({0: 1.0}, -INF, -1.0)], [0.0]))
None
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["INF", "Row", "minimise"]

INF = float("inf")
#: One constraint: coefficients by variable, then its lower and upper bound.
Row = tuple[Mapping[int, float], float, float]


def minimise(
    cost: Sequence[float], rows: Sequence[Row], lower: Sequence[float]
) -> np.ndarray | None:
    """The optimal ``x``, or None if the program is infeasible or unbounded."""
    import highspy

    n = len(cost)
    columns: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for r, (coefs, _, _) in enumerate(rows):
        for var, coef in coefs.items():
            columns[var].append((r, coef))
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, len(rows)
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lp.col_lower_ = np.asarray(lower, dtype=float)
    lp.col_upper_ = np.full(n, highspy.kHighsInf)
    lp.row_lower_ = np.array([max(low, -highspy.kHighsInf) for _, low, _ in rows], dtype=float)
    lp.row_upper_ = np.array([min(high, highspy.kHighsInf) for _, _, high in rows], dtype=float)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.cumsum([0] + [len(c) for c in columns])
    lp.a_matrix_.index_ = np.array([r for c in columns for r, _ in c], dtype=np.int32)
    lp.a_matrix_.value_ = np.array([v for c in columns for _, v in c], dtype=float)
    # the public highspy.Highs prints HiGHS's banner on construction, before
    # output_flag can be set (ERGO-Code/HiGHS#1702): its base class does not
    solver = highspy._Highs()  # type: ignore[attr-defined]
    solver.setOptionValue("output_flag", False)
    solver.passModel(lp)
    solver.run()
    if solver.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return None
    return np.array(solver.getSolution().col_value[:n])
