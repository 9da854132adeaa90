"""Distances between simulated and measured values.

The campaign objective scales each target's miss by its measured scatter (or by its stated
tolerance over k), so an angle in degrees and a draught in newtons can be summed; the
papers' own measures (relative error; ucgul2020's E_d and E_v) are in :mod:`calib.measures`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from calib.space import Target


def z_score(sim_mean: float, target: Target) -> float:
    """(sim - measured mean) / the target's :attr:`~calib.space.Target.miss_scale` (its
    measured sd unless it states a tolerance)."""
    return (sim_mean - target.mean) / target.miss_scale


def objective(sim_means: Mapping[str, float], targets: Sequence[Target]) -> float:
    """Weighted mean of squared z-scores over targets; inf if any target has no value."""
    total, wsum = 0.0, 0.0
    for t in targets:
        v = sim_means.get(t.name)
        if v is None or not math.isfinite(v):
            return math.inf
        total += t.weight * z_score(v, t) ** 2
        wsum += t.weight
    return total / wsum if wsum else math.inf


def tolerance_band(target: Target, k: float, sim_sd: float, n_sim: int) -> float:
    """Half-width of the search's band around the target, in the measure's units: the
    target's equivalence margin (:meth:`Target.margin`: its stated ``tolerance``, else
    k x sd_measured) combined with k times the simulated mean's standard error,
    sqrt(margin^2 + k^2 sd_sim^2 / n_sim). Without a stated tolerance this is
    k x sqrt(sd_measured^2 + sd_sim^2 / n_sim). A stated tolerance is the user's margin, so
    the band that triggers a verification (and trial and error's "inside") is built on it:
    on k x sd, a tolerance tighter than that let trial and error declare a run outside it."""
    return math.sqrt(target.margin(k) ** 2 + k**2 * sim_sd**2 / max(n_sim, 1))


def mean_and_se(values: Sequence[float]) -> tuple[float, float, int]:
    """Mean, its standard error and the count of finite values."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    if len(v) == 0:
        return math.nan, math.nan, 0
    se = float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan
    return float(v.mean()), se, len(v)
