"""Designs of experiments: the points a campaign runs before (or instead of) searching.

Each design returns a list of points ``{parameter name: value}``; discrete parameters
take their levels (``off`` included), continuous ones values within their bounds.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from scipy.stats import qmc

from calib.space import Parameter

Point = dict[str, Any]


def _from_unit(params: list[Parameter], u: np.ndarray) -> list[Point]:
    return [{p.name: p.from_unit(x) for p, x in zip(params, row, strict=True)} for row in u]


def table(rows: list[dict[str, Any]]) -> list[Point]:
    """An explicit table (e.g. kure2021's Table 3, replayed as written)."""
    return [dict(r) for r in rows]


def full_factorial(params: list[Parameter], levels: int = 3) -> list[Point]:
    """Every combination: discrete parameters at their levels, continuous at ``levels``
    evenly spaced values (in their scale)."""
    axes = []
    for p in params:
        if p.discrete:
            axes.append(list(p.levels))
        else:
            axes.append([p.from_unit(u) for u in np.linspace(0, 1, levels)])
    return [dict(zip([p.name for p in params], combo, strict=True)) for combo in itertools.product(*axes)]


def latin_hypercube(params: list[Parameter], n: int, seed: int = 0) -> list[Point]:
    """Latin hypercube of ``n`` points (scipy.stats.qmc, optimised for space filling)."""
    u = qmc.LatinHypercube(d=len(params), seed=seed, optimization="random-cd").random(n)
    return _from_unit(params, u)


def sobol(params: list[Parameter], n: int, seed: int = 0) -> list[Point]:
    """Scrambled Sobol points; ``n`` is rounded up to a power of two, as Sobol needs."""
    m = int(np.ceil(np.log2(max(n, 1))))
    u = qmc.Sobol(d=len(params), scramble=True, seed=seed).random_base2(m)
    return _from_unit(params, u)[: max(n, 1)]


def one_factor_at_a_time(params: list[Parameter]) -> list[Point]:
    """The papers' sequence: a base point (each parameter's ``start``, or its middle),
    then each parameter moved alone through its levels (or low / high end)."""
    base = {p.name: (p.start if p.start is not None else p.from_unit(0.5)) for p in params}
    points = [dict(base)]
    for p in params:
        values = p.levels if p.discrete else [p.from_unit(0.0), p.from_unit(1.0)]
        for v in values:
            if v != base[p.name]:
                points.append({**base, p.name: v})
    return points


#: the most points a design may have: far past any budget, and enumerating more (a
#: factorial of many levels) would hang before anything runs
MAX_DESIGN_POINTS = 100_000


def design_size(
    kind: str, params: list[Parameter], runs: int = 0, levels: int = 3, rows: list | None = None
) -> int:
    """How many points :func:`make_design` gives, counted without making them."""
    if kind == "none":
        return 0
    if kind == "table":
        return len(rows or [])
    if not params:
        return 1
    if kind == "factorial":
        return math.prod(len(p.levels) if p.discrete else levels for p in params)
    if kind == "oat":
        return len(one_factor_at_a_time(params))
    return runs or 2 * len(params) + 2


def make_design(
    kind: str,
    params: list[Parameter],
    runs: int = 0,
    levels: int = 3,
    rows: list[dict[str, Any]] | None = None,
    seed: int = 0,
) -> list[Point]:
    """Dispatch on the doe.yaml ``design.kind``."""
    n = runs or 2 * len(params) + 2
    if kind == "none" or not params and kind != "table":
        return [] if kind == "none" else [{}]
    if kind == "table":
        return table(rows or [])
    if kind == "factorial":
        return full_factorial(params, levels)
    if kind == "lhs":
        return latin_hypercube(params, n, seed)
    if kind == "sobol":
        return sobol(params, n, seed)
    if kind == "oat":
        return one_factor_at_a_time(params)
    raise ValueError(f"unknown design kind '{kind}'")
