"""The diagnosis's tuning constants, named and documented in one place.

A doe.yaml may override any of them under ``diagnosis:`` (see docs/diagnosis.md); the
defaults are what the proof bench (bench/diagnosis_proof.py) was measured with.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from calib.settings import from_mapping


@dataclass(frozen=True)
class DiagnosisSettings:
    """Every threshold of locate, name and model.

    Phases and features
    - ``entry_start_fraction``: the entry phase starts at this fraction of the steady
      window's end (the first millimetres are the tool's front meeting the bed).
    - ``exit_min_fraction``: an exit phase needs at least this fraction of the window's
      length after the window, else its few samples are no phase of their own.
    - ``approach_min_samples``: recorded samples before the tool touches the bed
      (x_m < 0) needed for an approach feature.
    - ``min_window_coverage``: a recording that ends inside the steady window must still
      cover this fraction of it; both sides' steady features are then taken over the
      part it covers (a shorter stretch of the simulated trace would compare unlike).
    - ``approach_batches``: with a single recorded pass, the approach mean's scatter is
      the spread of the means of this many consecutive stretches of it (batch means:
      load-cell noise is correlated in time, so more samples per second are not more
      information); its degrees of freedom are one fewer.
    - ``approach_scatter_inflation``: with fewer than two samples per batch, the sample
      SD / sqrt(samples) times this instead.

    - ``unit_factor``: a recorded steady draught this many times larger or smaller
      than the baseline model's at every condition stops the diagnosis as a unit error
      (kN in a column of N): no missing physics is that large.

    Statistics
    - ``alpha``: the significance level of every test (located residuals are
      Bonferroni-corrected over the features).
    - ``correlation_shrinkage``: weight of the identity in the features' correlation
      matrix (a few seeds estimate it poorly; 1 = independent features).
    - ``time_shift_min_s`` / ``time_shift_min_samples``: a delay between recorded and
      simulated rise is reported when larger than both.

    Naming
    - ``probe_fraction``: a deck candidate's signature run moves its parameter this
      fraction of the way from the baseline to the far end of its range.
    - ``far_probe``: a second signature run at the far end itself. Between the two
      probes the response is then interpolated, not extrapolated from the first (an
      effect that sets in late, as a base plate's friction below about 0.4, is then
      seen at its size); it costs one more run per deck candidate, condition and seed.
    - ``bic_margin``: a candidate or a second effect must lower the BIC by more than
      this to be named (2: "positive" evidence on Kass and Raftery's scale).
    - ``max_effects``: the largest set forward selection builds.
    - ``at_bound_fraction``: a fitted value within this fraction of the range from an
      end is "at its bound".
    - ``lag_grid``: tau values tried for the sensor lag before the local fit.

    Model (re-calibration with the campaign machinery)
    - ``refit_design_runs``: Latin-hypercube points per refitted parameter.
    - ``refit_search_points``: surrogate proposals after the design.
    - ``refit_verify_replicates``: fresh seeds that verify the refitted point.
    - ``refit_tolerance``: the declaration tolerance (in target sd units).
    """

    entry_start_fraction: float = 0.02
    exit_min_fraction: float = 0.3
    approach_min_samples: int = 5
    min_window_coverage: float = 0.5
    approach_batches: int = 5
    approach_scatter_inflation: float = 3.0
    unit_factor: float = 30.0
    alpha: float = 0.05
    correlation_shrinkage: float = 0.5
    time_shift_min_s: float = 0.1
    time_shift_min_samples: int = 5
    probe_fraction: float = 0.5
    far_probe: bool = True
    bic_margin: float = 2.0
    max_effects: int = 2
    at_bound_fraction: float = 0.02
    lag_grid: int = 14
    refit_design_runs: int = 3
    refit_search_points: int = 3
    refit_verify_replicates: int = 2
    refit_tolerance: float = 2.0

    # probabilities and fractions of a length
    RANGES: ClassVar[dict[str, tuple[float, float]]] = {
        "alpha": (1e-6, 0.5),
        "entry_start_fraction": (0.0, 1.0),
        "exit_min_fraction": (0.0, 1.0),
        "min_window_coverage": (0.0, 1.0),
        "approach_batches": (2, 1000),  # a spread needs two batch means
        "correlation_shrinkage": (0.0, 1.0),
        "probe_fraction": (0.0, 1.0),
        "at_bound_fraction": (0.0, 0.5),
    }

    @classmethod
    def from_mapping(cls, values: dict[str, Any] | None) -> DiagnosisSettings:
        """Defaults with ``values`` (a doe.yaml's ``diagnosis:`` section) on top
        (:func:`calib.settings.from_mapping`)."""
        return from_mapping(cls, values)
