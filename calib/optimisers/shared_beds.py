"""The runs a surrogate's GPs stand on, and what shared beds do to its evidence.

On a bin test the search's runs share settled beds (one per search replicate) while each
verification seed pours its own: a GP over all of them takes the beds' offsets for noise.
:class:`SharedBeds` keeps, per run told, the bed it stood on, and builds the GP on the
search's beds alone that :func:`~calib.optimisers.equivalence.shared_bed_interval` weighs
against the seeds' own level. A mixin of :class:`~calib.optimisers.surrogate.SurrogateOptimiser`:
it reads the optimiser's ``obs``, ``u``, ``seed``, ``settings``, ``verify``,
``max_verify`` and ``_verifying``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import stats

from calib.optimisers.equivalence import LEVEL, Interval, between_bed_variance, shared_bed_interval
from calib.optimisers.gp import GaussianProcess
from calib.space import VERIFY_SEED0, Target


class SharedBeds:
    """Bed bookkeeping and the search-bed model of a surrogate (see the module)."""

    def _init_beds(self) -> None:
        # the settled beds the search runs stand on when they share them (a bin test: one
        # per search replicate; the campaign sets it), 0 when each run makes its own (a
        # pile): 'model' evidence then counts the beds' offset (shared_bed_interval)
        self.search_beds = 0
        # per run told, the bed it stood on: its seed as the campaign tells it, or, untold,
        # one bed for the search runs and one of its own for each verification seed
        self._beds: list[Any] = []
        self._search_models: tuple[int, dict[str, Any]] = (-1, {})  # (len(obs), per target)

    def _note_bed(self, bed: int | None, verifying: bool) -> None:
        """The bed of the run just told (after ``obs`` got it): its seed, or untold, the
        search's bed or, while ``verifying``, one of its own."""
        if bed is None:
            bed = f"fresh-{len(self.obs)}" if verifying else "search"
        self._beds.append(bed)

    def _rows(self, t: Target, search_only: bool = False) -> list[int]:
        """The runs a target's GP is fitted on (:meth:`_fit`'s filter), as indices of obs;
        with ``search_only`` those on the search's beds alone."""
        return [
            i
            for i, (_, v) in enumerate(self.obs)
            if v is not None
            and np.isfinite(v.get(t.name, np.nan))
            and (not search_only or self._on_search_bed(i))
        ]

    def _on_search_bed(self, i: int) -> bool:
        b = self._beds[i]
        return b == "search" or (isinstance(b, int) and b < VERIFY_SEED0)

    def _search_model(self, t: Target) -> tuple[GaussianProcess, float, int] | None:
        """A GP on the runs on the search's beds alone (the verification seeds left out),
        one run's scatter on one bed (a GP on the bed most of them stood on: without the
        bed-to-bed part, which a GP over several beds takes for noise) and the number of
        search beds; None while too few. Cached per run told."""
        if self._search_models[0] != len(self.obs):
            self._search_models = (len(self.obs), {})
        cache = self._search_models[1]
        if t.name not in cache:
            cache[t.name] = None
            rows = self._rows(t, search_only=True)
            labels = [self._beds[i] for i in rows]
            if len(rows) >= self.settings.min_observations:
                gp = self._gp_on(t, rows)
                common = max(set(labels), key=labels.count)
                mine = [i for i in rows if self._beds[i] == common]
                one_bed = gp if len(mine) == len(rows) else None
                if one_bed is None and len(mine) >= self.settings.min_observations:
                    one_bed = self._gp_on(t, mine)
                run_sd = (one_bed or gp).noise_sd
                cache[t.name] = (gp, run_sd, len(set(labels)))
        return cache[t.name]

    def _gp_on(self, t: Target, rows: list[int]) -> GaussianProcess:
        X = np.array([self.u(self.obs[i][0]) for i in rows])
        y = np.array([self.obs[i][1][t.name] for i in rows], float)
        return GaussianProcess(X, y, seed=self.seed, settings=self.settings)

    def _shared_bed_evidence(
        self, t: Target, seeds: Interval, lab_se: float, lab_df: float
    ) -> tuple[Interval, float] | None:
        """The equivalence interval when the search runs shared beds and the seeds show
        the beds scatter (:func:`shared_bed_interval`), and the beds' sd; None otherwise
        (no shared beds: a pile; the seeds no noisier than one bed's runs; too few runs),
        when the model over every run stands."""
        if not self.search_beds:
            return None
        model = self._search_model(t)
        if model is None:
            return None
        gp, run_sd, n_beds = model
        between = between_bed_variance(seeds, run_sd)
        if between == 0.0:
            return None
        mu, sd = gp.mean_sd(self.u(self._verifying)[None])
        iv = shared_bed_interval(float(mu[0]), float(sd[0]), n_beds, seeds, t.mean, between, lab_se, lab_df)
        return iv, math.sqrt(between)

    def _shared_bed_plan(
        self, t: Target, u: np.ndarray, seen: Interval, done: int, delta: float, lab_se: float, lab_df: float
    ) -> int | None:
        """Seeds in all that a shared-bed test (:func:`shared_bed_interval`) at unit point
        ``u`` needs to pass with probability ``settings.verify_power`` if the seeds so far
        (``seen``) have their mean and scatter right; None past ``max_verify``."""
        gp, run_sd, n_beds = self._search_model(t)
        mu, sd = gp.mean_sd(u[None])
        between = between_bed_variance(seen, run_sd)
        z = float(stats.norm.ppf(self.settings.verify_power))
        for n in range(max(done + 1, self.verify), self.max_verify + 1):
            future = Interval(seen.diff, 0.0, delta, n, n - 1, seen.sd, lab_se)
            iv = shared_bed_interval(
                float(mu[0]), float(sd[0]), n_beds, future, t.mean, between, lab_se, lab_df
            )
            t_q = float(stats.t.ppf(0.5 + LEVEL / 2, iv.df))
            if abs(iv.diff) + (t_q + z) * math.sqrt(iv.sd**2 + lab_se**2) < delta:
                return n
        return None
