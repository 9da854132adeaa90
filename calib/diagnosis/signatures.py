"""Signatures: what moving a deck candidate's parameter does to every feature.

Each deck candidate is simulated at the fitted conditions with its parameter at a
probe value, with the baseline's seeds (and beds, where the parameter is a pass-level
one), so the paired difference candidate - baseline is the effect, not the noise.
"""

from __future__ import annotations

import math

import numpy as np

from calib.diagnosis.features import FeatureTable, Key, kind
from calib.diagnosis.locate import Floor


def signature(
    cand: FeatureTable, base: FeatureTable, keys: list[Key], floor: Floor, own_beds: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error of the paired (same seed) differences per feature.

    The differences' scatter is pooled per feature kind over conditions and phases
    (a few seeds give no usable SD per feature). A candidate with its own beds (a PSD,
    a compaction) keeps at least the bed-to-bed scatter of a difference, sqrt(2) x
    the floor, since pairing cannot remove what differs between its beds and the
    baseline's."""
    diffs = {}
    for key in keys:
        c, b = cand.values.get(key, {}), base.values.get(key, {})
        reps = sorted(set(c) & set(b))
        diffs[key] = np.array([c[r] - b[r] for r in reps], float)
    pooled: dict[str, float] = {}
    for k in {kind(key[1], key[2]) for key in keys}:
        ds = [d for key, d in diffs.items() if kind(key[1], key[2]) == k and len(d) > 1]
        num = sum(float(np.sum((d - d.mean()) ** 2)) for d in ds)
        dof = sum(len(d) - 1 for d in ds)
        bed = floor.sd.get(k, 0.0) * math.sqrt(2)
        pooled[k] = math.sqrt(num / dof) if dof else bed
        if own_beds:
            pooled[k] = max(pooled[k], bed)
    s = np.array([float(diffs[k].mean()) if len(diffs[k]) else 0.0 for k in keys])
    se = np.array(
        [pooled[kind(k[1], k[2])] / math.sqrt(len(diffs[k])) if len(diffs[k]) else 0.0 for k in keys]
    )
    return s, se
