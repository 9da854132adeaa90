"""Trial and error, one factor at a time: the papers' manual practice, for comparison."""

from __future__ import annotations

import math

import numpy as np

from calib.objectives import objective, tolerance_band
from calib.optimisers.base import Ask, Declaration, Parameter, Point, _Base


class TrialAndError(_Base):
    """One factor at a time from ``start``, the way kure2021 and ucgul2020 calibrated:
    each step judged by a single run; stop at the first run inside the band."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.current: Point = {
            p.name: (p.start if p.start is not None else p.from_unit(0.5)) for p in self.params
        }
        self.current_loss = math.inf
        self.steps = {p.name: (p.step if p.step else None) for p in self.params}
        self.unit_step = {p.name: 0.25 for p in self.params}
        self.i = 0
        self.direction = 1
        self.tried_both = False
        self._pending: Point | None = None
        self.stalled = False

    def _move(self, point: Point, p: Parameter, direction: int) -> Point:
        if p.discrete:
            idx = p.levels.index(point[p.name]) if point[p.name] in p.levels else 0
            j = int(np.clip(idx + direction, 0, len(p.levels) - 1))
            return {**point, p.name: p.levels[j]}
        if self.steps[p.name]:
            lo, hi = p.bounds
            return {**point, p.name: float(np.clip(point[p.name] + direction * self.steps[p.name], lo, hi))}
        u = p.to_unit(point[p.name]) + direction * self.unit_step[p.name]
        return {**point, p.name: p.from_unit(u)}

    def ask(self, n: int = 1) -> list[Ask]:
        if self.declared or self.stalled:
            return []
        if not self.obs:
            self._pending = dict(self.current)
        else:
            p = self.params[self.i % len(self.params)]
            self._pending = self._move(self.current, p, self.direction)
        return [Ask(self._pending, 1)]

    def follow(self, phase: str, point: Point, n: int) -> Ask:
        """Run what a campaign's store ran at this trial (``point``) instead of the ask
        just made: a resumed campaign whose steps changed since keeps to its stored path.
        Each stored run is told as usual, so the steps, the direction and the current best
        go on from the stored path once it runs out. ``phase`` and ``n`` are the store's
        (trial and error has one phase, one run a step)."""
        self._pending = dict(point)
        return Ask(self._pending, 1)

    def tell(self, point: Point, values: dict[str, float] | None, bed: int | None = None) -> None:
        super().tell(point, values, bed)
        loss = objective(values or {}, self.targets)
        inside = values is not None and all(
            t.name in values and abs(values[t.name] - t.mean) <= tolerance_band(t, self.k, 0.0, 1)
            for t in self.targets
        )
        if loss < self.current_loss:
            self.current, self.current_loss = dict(point), loss
            self.tried_both = False
        elif self.obs and len(self.obs) > 1:
            if not self.tried_both:
                self.direction, self.tried_both = -self.direction, True
            else:
                p = self.params[self.i % len(self.params)]
                self.unit_step[p.name] /= 2
                if self.steps[p.name]:
                    self.steps[p.name] /= 2
                self.i += 1
                self.direction, self.tried_both = 1, False
                if all(s < 0.01 for s in self.unit_step.values()):
                    self.stalled = True
        if inside:
            self.declared = Declaration(
                dict(point),
                {t.name: (values[t.name], math.nan) for t in self.targets},
                self.runs,
                "first single run inside the band",
                verified=False,
            )
