"""Features: recordings and simulations reduced to the same numbers.

A feature key is ``(condition, observable, phase)``. Observables carry their unit in
their name (``draught_N``, ``vertical_N``, ``angle_deg``, ``energy_J``...). Phases of a
force trace, in travel x (m) from where the tool touches the bed:

- ``approach``: x < 0, before the tool touches the bed. The true force there is zero,
  so an offset or a drift of the load cell shows, and so does its absence.
- ``entry``: from a few mm to the steady window, while the tool fills with soil.
- ``steady``: the steady window, the level of the force.
- ``exit``: after the window, if the trace goes on long enough.
- ``slope``: the force's slope along the steady window (N/m).

``vertical_over_draught`` (phase ``steady``) is the ratio of the steady means. A measure
with no phase (a pile's angle, a furrow's area) has phase ``value``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from calib.diagnosis.settings import DiagnosisSettings

Key = tuple[str, str, str]  # (condition, observable, phase)
FORCE = {"draught_N": "Fx_N", "vertical_N": "Fz_N"}
RATIO = "vertical_over_draught"
LEVEL_PHASES = ("entry", "steady", "exit")
VALUE = "value"


def phases(
    window: tuple[float, float], x_max: float, settings: DiagnosisSettings
) -> dict[str, tuple[float, float]]:
    """Trace phases (travel ranges in m) for a steady window and a trace end."""
    lo, hi = window
    out = {"entry": (settings.entry_start_fraction * hi, lo), "steady": (lo, hi)}
    if x_max - hi >= settings.exit_min_fraction * (hi - lo):
        out["exit"] = (hi, x_max)
    return out


def kind(observable: str, phase: str) -> str:
    """Features that share a scatter: per force channel its levels (entry, steady,
    exit), its slope and its approach mean; the ratio; each scalar measure on its own."""
    if observable in FORCE:
        return f"{observable}:{'level' if phase in LEVEL_PHASES else phase}"
    return observable


def trace_features(
    trace: pd.DataFrame, window: tuple[float, float], x_max: float, settings: DiagnosisSettings
) -> dict[tuple[str, str], float]:
    """(observable, phase) -> value of one force trace: mean force (N) per phase,
    the steady slope (N/m) and the vertical-to-draught ratio."""
    feats: dict[tuple[str, str], float] = {}
    x = trace.x_m.to_numpy()
    for obs, col in FORCE.items():
        if col not in trace:
            continue
        f = trace[col].to_numpy(dtype=float)
        pre = x < 0
        if pre.sum() >= settings.approach_min_samples:
            feats[(obs, "approach")] = float(f[pre].mean())
        for ph, (a, b) in phases(window, x_max, settings).items():
            sel = (x >= a) & (x <= b)
            if sel.any():
                feats[(obs, ph)] = float(f[sel].mean())
        sel = (x >= window[0]) & (x <= window[1])
        if sel.sum() >= 3:
            feats[(obs, "slope")] = float(np.polyfit(x[sel], f[sel], 1)[0])
    fx, fz = feats.get(("draught_N", "steady")), feats.get(("vertical_N", "steady"))
    if fx is not None and fz is not None and abs(fx) > 0:
        feats[(RATIO, "steady")] = fz / fx
    return feats


def approach_scatter(trace: pd.DataFrame, settings: DiagnosisSettings) -> dict[str, float]:
    """Scatter (N) of one trace's approach means, from its own samples. Load-cell noise
    is correlated in time, so the sample SD / sqrt(samples) shrinks with the sampling
    rate while the mean's real scatter does not: the approach is cut into
    ``approach_batches`` stretches and their means' spread is the mean's standard error
    (never below the independent-sample one). Too few samples for that: the
    independent-sample error times ``approach_scatter_inflation``."""
    out = {}
    pre = trace[trace.x_m < 0]
    if len(pre) < settings.approach_min_samples:
        return out
    b = settings.approach_batches
    for obs, col in FORCE.items():
        if col not in pre:
            continue
        f = pre[col].to_numpy(dtype=float)
        iid = float(np.std(f, ddof=1)) / math.sqrt(len(f))
        if len(f) >= 2 * b:
            means = [float(x.mean()) for x in np.array_split(f, b)]
            out[obs] = max(float(np.std(means, ddof=1)) / math.sqrt(b), iid)
        else:
            out[obs] = settings.approach_scatter_inflation * iid
    return out


def measure_features(measures: dict, observables: set[str]) -> dict[tuple[str, str], float]:
    """(observable, phase) -> value of a run's scalar measures (result.json)."""
    out = {}
    for obs in observables:
        v = measures.get(obs)
        if isinstance(v, (int, float)) and math.isfinite(float(v)):
            out[(obs, "steady" if obs in FORCE else VALUE)] = float(v)
    return out


@dataclass
class FeatureTable:
    """Feature values: per key either replicate values ``{replicate: value}`` or a
    summary ``(mean, sd, n)`` given by the lab. ``own_se`` holds standard errors a
    single trace measures for itself (the approach phase)."""

    values: dict[Key, dict[str, float]] = field(default_factory=dict)
    summary: dict[Key, tuple[float, float, int]] = field(default_factory=dict)
    own_se: dict[Key, float] = field(default_factory=dict)

    def add(self, condition: str, replicate: str, feats: dict[tuple[str, str], float]) -> None:
        for (obs, ph), v in feats.items():
            self.values.setdefault((condition, obs, ph), {})[str(replicate)] = v

    def keys(self) -> set[Key]:
        return set(self.values) | set(self.summary)

    def conditions(self) -> list[str]:
        return sorted({k[0] for k in self.keys()})

    def stats(self, key: Key) -> tuple[float, float, int]:
        """(mean, sd, n); sd is NaN with fewer than two values."""
        if key in self.summary:
            return self.summary[key]
        v = np.asarray(list(self.values.get(key, {}).values()), float)
        v = v[np.isfinite(v)]
        if not len(v):
            return math.nan, math.nan, 0
        return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else math.nan, len(v)

    def only(self, conditions: list[str]) -> FeatureTable:
        """The features of ``conditions`` alone."""
        keep = set(conditions)
        return FeatureTable(
            {k: v for k, v in self.values.items() if k[0] in keep},
            {k: v for k, v in self.summary.items() if k[0] in keep},
            {k: v for k, v in self.own_se.items() if k[0] in keep},
        )

    def finite(self) -> bool:
        return any(math.isfinite(self.stats(k)[0]) for k in self.keys())


def unit_mismatch(rec: FeatureTable, sim: FeatureTable, factor: float) -> tuple[str, float, float] | None:
    """A recorded steady draught (N) more than ``factor`` times larger or smaller than the
    simulated one at every condition holding both: a unit (kN written as N), not missing
    physics, which no candidate could explain. Returns (condition, recorded mean,
    simulated mean) of the condition nearest to agreeing, else None."""
    pairs = []
    for key in rec.keys() & sim.keys():
        if key[1:] != ("draught_N", "steady"):
            continue
        r, s = rec.stats(key)[0], sim.stats(key)[0]
        if math.isfinite(r) and math.isfinite(s) and r != 0 and s != 0:
            pairs.append((abs(math.log(abs(r / s))), key[0], r, s))
    if not pairs or min(p[0] for p in pairs) <= math.log(factor):
        return None
    _, cond, r, s = min(pairs)
    return cond, r, s
