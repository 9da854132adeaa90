"""What every optimiser shares: the surrogate's settings, an :class:`Ask`, a
:class:`Declaration`, and the ask/tell base class."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from calib.settings import from_mapping
from calib.space import Parameter, Target

Point = dict[str, Any]


@dataclass(frozen=True)
class SurrogateSettings:
    """The surrogate's tuning constants; a doe.yaml overrides them under
    ``optimiser: {settings: {...}}``. Distances are in the unit cube of the parameters.

    Gaussian process: ``length_scale_bounds``, ``signal_variance_bounds`` and
    ``noise_variance_bounds`` (variances in units of the residual's SD squared) bound
    the hyperparameters; ``start_length_scale`` / ``start_noise_variance`` start the
    first of ``1 + restarts`` likelihood maximisations.

    Search: ``candidates`` Sobol points plus ``local_candidates`` jittered copies of
    done points (``local_jitter``); ``min_observations`` successful runs before a model
    is fitted; ``batch_min_spacing`` between the points of one batch.

    Stop rules: the model declares when its mean plus two of its sd lies within
    ``declare_band_fraction`` of the tolerance band; a target is out of reach after at
    least max(``reach_min_runs``, ``reach_runs_per_parameter`` x parameters) runs, when
    every candidate's mean ± ``reach_sd`` of its posterior sd (the trend's uncertainty
    included) lies beyond the target's equivalence margin; a point
    whose verification failed keeps ``failed_exclusion_radius`` of space closed.

    Cost: where the campaign can estimate a run's cost, candidates whose expected loss
    (squared misses in target SDs) is within ``cost_loss_slack`` of the lowest count as
    equally good and the cheapest of them is run or verified; 0 (the default) keeps the
    plain order, so the asks of campaigns already stored stay as they were.

    Declaration: ``equivalence`` is where the equivalence test's interval comes from,
    'seeds' (the verification seeds alone) or 'model' (the GP's posterior over every
    run, vetoed by the seeds); see :mod:`calib.optimisers.equivalence`. ``equivalent_to``
    is what the simulated mean is shown equivalent to: 'reported' (the target's mean taken
    as exact) or 'material' (its own standard error, sd / sqrt(n), folded in: a Welch
    interval, the stricter test). A verification asks
    for as many seeds as its test needs to pass with probability ``verify_power`` if the
    model's predicted miss is right, and is not started (or not grown) when that is more
    than the doe's ``max_verify_replicates``; nor is it started before the model's mean
    plus ``verify_trigger_sd`` of its posterior sd lies inside every target's margin.
    Under 'model' evidence the interval widens where the seeds scatter more than the
    GP's noise level, or where that level's ``local_noise_confidence`` upper bound (the
    GP's spare runs pooled with the seeds; 0: no bound) exceeds it."""

    length_scale_bounds: tuple[float, float] = (0.08, 4.0)
    signal_variance_bounds: tuple[float, float] = (1e-3, 10.0)
    noise_variance_bounds: tuple[float, float] = (1e-4, 4.0)
    start_length_scale: float = 0.5
    start_noise_variance: float = 0.3
    restarts: int = 4
    candidates: int = 2048
    local_candidates: int = 256
    local_jitter: float = 0.05
    min_observations: int = 3
    batch_min_spacing: float = 0.08
    declare_band_fraction: float = 0.6
    reach_min_runs: int = 8
    reach_runs_per_parameter: int = 4
    reach_sd: float = 3.0
    failed_exclusion_radius: float = 0.05
    cost_loss_slack: float = 0.0
    equivalence: str = "model"
    equivalent_to: str = "reported"
    verify_power: float = 0.5
    verify_trigger_sd: float = 1.0
    local_noise_confidence: float = 0.9

    CHOICES: ClassVar[dict[str, tuple[str, ...]]] = {
        "equivalence": ("seeds", "model"),
        "equivalent_to": ("reported", "material"),
    }
    RANGES: ClassVar[dict[str, tuple[float, float]]] = {
        "verify_power": (0.01, 0.99),
        "declare_band_fraction": (0.01, 1.0),  # a fraction of the band: more would declare outside it
    }

    def __post_init__(self) -> None:
        if not 0 <= self.local_noise_confidence < 1:
            raise ValueError(f"local_noise_confidence: {self.local_noise_confidence!r} is not in [0, 1)")

    @classmethod
    def from_mapping(cls, values: dict[str, Any] | None) -> SurrogateSettings:
        """Defaults with ``values`` on top (:func:`calib.settings.from_mapping`)."""
        return from_mapping(cls, values)


@dataclass
class Ask:
    """A point to simulate and how many replicate seeds (``replicates``) it needs;
    ``phase`` is 'search' or 'verify'."""

    point: Point
    replicates: int = 1
    phase: str = "search"


@dataclass
class Declaration:
    point: Point
    predicted: dict[str, tuple[float, float]]  # target -> (mean, sd of the mean), model units
    runs_used: int
    note: str = ""
    uncertainty: dict[str, tuple[float, float]] = field(default_factory=dict)  # param -> interval
    # passed an equivalence test on fresh seeds; False: a candidate on weaker evidence (a
    # single run inside the band, or the model alone with verify_replicates: 0)
    verified: bool = True


class _Base:
    def __init__(
        self,
        params: list[Parameter],
        targets: list[Target],
        tolerance: float = 2.0,
        replicates: int = 1,
        verify: int = 3,
        seed: int = 0,
        max_verify: int = 0,
    ):
        self.params, self.targets = params, targets
        self.k = tolerance
        self.replicates, self.verify = replicates, verify
        # an equivalence test needs a scatter, so at least two seeds when it verifies at all
        self.max_verify = max(max_verify or 4 * verify, verify, 2 if verify else 0)
        self.seed = seed
        self.obs: list[tuple[Point, dict[str, float] | None]] = []
        self.declared: Declaration | None = None

    def u(self, point: Point) -> np.ndarray:
        return np.array([p.to_unit(point[p.name]) for p in self.params])

    def point(self, u: np.ndarray) -> Point:
        return {p.name: p.from_unit(x) for p, x in zip(self.params, u, strict=True)}

    def tell(self, point: Point, values: dict[str, float] | None, bed: int | None = None) -> None:
        """One simulation's target values at ``point`` (None: the run failed). ``bed``: the
        settled bed it stood on, where runs share beds (a bin test: its seed)."""
        self.obs.append((dict(point), values))

    def best_guess(self) -> Point | None:
        """The point this optimiser would report undeclared; None: no model-based choice
        (the campaign then takes the run point with the best replicate-mean objective)."""
        return None

    @property
    def runs(self) -> int:
        return len(self.obs)


class NoOptimiser(_Base):
    """Design only: nothing to ask."""

    def ask(self, n: int = 1) -> list[Ask]:
        return []
