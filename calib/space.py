"""The search space and the targets: what a campaign varies and what it must match.

Plain data with no solver behind it, so that designs, objectives and optimisers can be
imported (and tested) without decks, LIGGGHTS or meshes. :mod:`calib.doe` builds these
from a doe.yaml.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from calib.config import OFF

# Replicate seeds by phase: search runs count from SEARCH_SEED0, the verification of a
# declared point from VERIFY_SEED0 and a validation from VALIDATION_SEED0, so that a
# verification or validation never reuses a bed the search saw. A doe's replicates must
# stay below the gap (calib.doe.schema checks).
SEARCH_SEED0 = 1
VERIFY_SEED0 = 501
VALIDATION_SEED0 = 1001
MAX_REPLICATES = VERIFY_SEED0 - SEARCH_SEED0


@dataclass
class Parameter:
    """A searched parameter: continuous (``bounds``, linear/log) or discrete ``levels``."""

    name: str  # as written in doe.yaml (an alias or a dotted case path)
    path: str
    bounds: tuple[float, float] | None = None
    scale: str = "linear"
    levels: list[Any] | None = None
    start: Any = None
    step: float | None = None

    @property
    def discrete(self) -> bool:
        return self.levels is not None

    def range_record(self) -> dict[str, Any]:
        """Its name and searched range as plain data (a store's ``doe`` meta keeps them);
        :meth:`from_range_record` reads it back."""
        bounds = list(self.bounds) if self.bounds is not None else None
        return {
            "name": self.name,
            "path": self.path,
            "bounds": bounds,
            "scale": self.scale,
            "levels": self.levels,
        }

    @classmethod
    def from_range_record(cls, r: dict[str, Any]) -> Parameter:
        bounds = tuple(r["bounds"]) if r["bounds"] is not None else None
        return cls(r["name"], r["path"], bounds, r["scale"], r["levels"])

    def to_unit(self, value: Any) -> float:
        """Map a value to [0, 1] (discrete: its level index; 'off' counts as 0)."""
        if self.discrete:
            nums = [level_number(v) for v in self.levels]
            x = level_number(value)
            i = int(np.argmin([abs(x - n) for n in nums]))
            return i / max(1, len(self.levels) - 1)
        lo, hi = self.bounds
        v = float(value)
        if self.scale == "log":
            return (math.log(v) - math.log(lo)) / (math.log(hi) - math.log(lo))
        return (v - lo) / (hi - lo)

    def from_unit(self, u: float) -> Any:
        u = float(np.clip(u, 0.0, 1.0))
        if self.discrete:
            return self.levels[int(round(u * (len(self.levels) - 1)))]
        lo, hi = self.bounds
        if self.scale == "log":
            return float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))))
        return float(lo + u * (hi - lo))


def level_number(v: Any) -> float:
    return 0.0 if v == OFF or v is None else float(v)


@dataclass
class Target:
    """A measured value to match: mean ± sd over n repeats of ``measure`` at ``condition``."""

    name: str
    measure: str
    condition: str
    mean: float
    sd: float
    n: int
    weight: float = 1.0
    trace: pd.DataFrame | None = None
    window_m: tuple[float, float] | None = None
    tolerance: float | None = None  # equivalence margin, in the measure's units
    k: float | None = None  # the doe's tolerance factor, set by load_doe (None: sd scales misses)

    def margin(self, k: float) -> float:
        """The equivalence margin a calibration must show the simulated mean within:
        the stated ``tolerance``, else k times the measured sd."""
        return self.tolerance if self.tolerance is not None else k * self.sd

    @property
    def miss_scale(self) -> float:
        """What a miss is divided by in the objective and the surrogate's loss, in the
        measure's units: the margin over k, which is the measured sd unless the target
        states its own tolerance. A stated tolerance is how close this target must come,
        so two targets weigh by what each must reach, not by how tightly the lab measured
        one of them (a tolerance 5x the lab's sd no longer pulls 25x harder than it needs)."""
        if self.tolerance is None or not self.k:
            return self.sd
        return self.tolerance / self.k


def stored_point(point: dict[str, Any]) -> dict[str, Any]:
    """A point as the store keeps it (JSON, anything else as text): the one form in which
    two points are compared, so a numpy float and a float are the same point."""
    return json.loads(json.dumps(point, default=str))


def point_key(point: dict[str, Any]) -> str:
    """A hashable, order-independent key of a point (see :func:`stored_point`)."""
    return json.dumps(stored_point(point), sort_keys=True)


def point_text(point: dict[str, Any]) -> str:
    """A point as one line for people: 'e 0.1412, Y 7.889e+06'."""
    return ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in point.items())


def same_point(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two points are the same point (see :func:`stored_point`)."""
    return stored_point(a) == stored_point(b)
