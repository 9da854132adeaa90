"""The declaration's equivalence test (two one-sided tests), as pure functions.

A calibration is declared only if the confidence interval of (simulated mean - target)
lies inside +-margin. Two sources of that interval:

* ``seeds``: the verification seeds at the point alone, Student's t on their own scatter.
  Simple and model-free, but it throws away every other run: at 1.5 deg of scatter per
  pour and a 1.0 deg margin it needs about 10 seeds even when the mean hits the target.
* ``model``: the surrogate's posterior of the mean response at the point, fitted on every
  run, the verification seeds included. Runs near the point carry evidence about it, so
  fewer fresh seeds are needed; the verification seeds must still not contradict it
  (:func:`combine`), which guards against a model that smooths over a local miss, and
  where they scatter more than the model's single noise level says, the model's interval
  widens in proportion (:func:`local_noise_inflation`): one noise level for the whole
  box is too confident where the response is locally noisier, and the level itself is
  an estimate, so the interval is taken at its upper confidence bound. On a bin test the
  search runs share their seeds' beds, and a model of them carries those beds' offset:
  where the seeds show beds scatter (:func:`between_bed_variance`), the interval weighs
  the search runs' model against the seeds' own level (:func:`shared_bed_interval`).

Either way a noisier model gives a wider interval, so it needs more seeds, never fewer.

The target's own standard error (the lab's sd / sqrt(n)) enters only when asked
(``lab_se``; ``optimiser.settings.equivalent_to: material``): the interval is then
Welch's, the simulated mean's error and the lab's in quadrature on Welch-Satterthwaite
degrees of freedom, and the test is for equivalence to the material's mean rather than to
the number reported. A margin no wider than the lab's own error then cannot be shown by
any number of seeds, and the seed plans say so (None).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

#: two one-sided tests at 5 % each: the 90 % interval
LEVEL = 0.90


@dataclass(frozen=True)
class Interval:
    """(simulated mean - target) with its two-sided ``LEVEL`` half-width, in the
    measure's units; ``n`` the runs behind it, ``df`` the t distribution's degrees."""

    diff: float
    half: float
    margin: float
    n: int
    df: float
    sd: float  # one run's scatter (seeds) or the mean's posterior sd (model)
    lab_se: float = 0.0  # the target's own standard error folded in (0: taken as exact)

    @property
    def verdict(self) -> str:
        """'equivalent' (the interval inside +-margin), 'different' (the mean itself
        outside) or 'undecided' (more evidence could settle it)."""
        if abs(self.diff) >= self.margin:
            return "different"
        return "equivalent" if abs(self.diff) + self.half < self.margin else "undecided"

    @property
    def lower(self) -> float:
        return self.diff - self.half

    @property
    def upper(self) -> float:
        return self.diff + self.half

    def seeds_needed(self) -> int | None:
        """Seeds a seed-based test at this scatter would need to pass with this mean
        (:func:`seeds_for_seed_test` at even odds; None: the mean is outside the margin,
        no seed count will do)."""
        return seeds_for_seed_test(self.diff, self.sd, self.margin, lab_se=self.lab_se)


def lab_error(sd: float, n: int) -> tuple[float, float]:
    """A target's own standard error sd / sqrt(n) (its units) and its degrees of freedom
    (n - 1; infinite for n = 1, whose sd came from elsewhere)."""
    n = max(int(n), 1)
    return sd / math.sqrt(n), (n - 1 if n > 1 else math.inf)


def welch_df(var_a: float, df_a: float, var_b: float, df_b: float, *more: float) -> float:
    """Welch-Satterthwaite degrees of freedom of var_a + var_b (+ further variance,
    degrees pairs in ``more``: variances of means); ``df_a`` itself when nothing is added
    (the others 0) or no term has finite degrees."""
    pairs = [(var_a, df_a), (var_b, df_b), *zip(more[0::2], more[1::2], strict=True)]
    added = sum(v for v, _ in pairs[1:] if v > 0)
    terms = [v * v / d for v, d in pairs if v > 0 and math.isfinite(d)]
    if added <= 0 or not terms:
        return df_a
    return sum(v for v, _ in pairs if v > 0) ** 2 / sum(terms)


def seed_interval(
    values: np.ndarray, target: float, margin: float, lab_se: float = 0.0, lab_df: float = math.inf
) -> Interval | None:
    """The interval from the verification seeds' own values (finite ones; None below 2);
    with ``lab_se`` Welch's, the target's standard error (``lab_df`` degrees) added."""
    ys = np.asarray(values, float)
    ys = ys[np.isfinite(ys)]
    n = len(ys)
    if n < 2:
        return None
    sd = float(ys.std(ddof=1))
    var = sd * sd / n
    df = welch_df(var, n - 1, lab_se**2, lab_df)
    half = float(stats.t.ppf(0.5 + LEVEL / 2, df)) * math.sqrt(var + lab_se**2)
    return Interval(float(ys.mean() - target), half, margin, n, df, sd, lab_se)


def model_interval(
    mean: float,
    sd: float,
    target: float,
    margin: float,
    n_runs: int,
    n_hyper: int,
    lab_se: float = 0.0,
    lab_df: float = math.inf,
) -> Interval:
    """The interval from a model's posterior mean and sd of the response at the point,
    fitted on ``n_runs`` runs with ``n_hyper`` fitted hyperparameters and trend terms
    (they cost degrees of freedom: Student's t on n_runs - n_hyper, at least 1); with
    ``lab_se`` Welch's, the target's standard error (``lab_df`` degrees) added."""
    df = welch_df(sd * sd, max(n_runs - n_hyper, 1), lab_se**2, lab_df)
    half = float(stats.t.ppf(0.5 + LEVEL / 2, df)) * math.sqrt(sd * sd + lab_se**2)
    return Interval(float(mean - target), half, margin, n_runs, df, float(sd), lab_se)


def between_bed_variance(seeds: Interval | None, run_sd: float) -> float:
    """The variance (the measure's units squared) of a settled bed's offset: fresh seeds,
    each on its own bed, scatter as bed and run together; ``run_sd`` is one run's scatter
    on one bed. (seeds' sd^2 - run_sd^2)+; 0 without seeds or a finite run scatter."""
    if seeds is None or not (math.isfinite(seeds.sd) and math.isfinite(run_sd)):
        return 0.0
    return max(seeds.sd**2 - run_sd**2, 0.0)


def shared_bed_interval(
    search_mean: float,
    search_sd: float,
    search_beds: int,
    seeds: Interval,
    target: float,
    between: float,
    lab_se: float = 0.0,
    lab_df: float = math.inf,
) -> Interval:
    """The interval of (bed-averaged mean - target) when the search runs shared their beds
    (a bin test: one bed per search seed) and the verification seeds each stood on a bed
    of their own. The search runs' model gives the response at the point on its
    ``search_beds`` beds (``search_mean`` +- ``search_sd``, its posterior): their offset is
    in it, of variance ``between`` / search_beds. The seeds give the bed-averaged mean
    directly, at their own scatter. The two are weighed by their precisions: while the
    seeds are few the model carries the shape near the point, and as they add up their
    level wins. Student's t on the seeds' degrees (the beds' variance is theirs), Welch's
    with the lab's error (``lab_se``, ``lab_df``)."""
    var_s = search_sd**2 + between / max(search_beds, 1)
    var_k = seeds.sd**2 / seeds.n
    w_s = (1 / var_s) / (1 / var_s + 1 / var_k)
    mean = w_s * search_mean + (1 - w_s) * (seeds.diff + target)
    var = 1 / (1 / var_s + 1 / var_k)
    df_k = max(seeds.n - 1, 1)
    df = welch_df(w_s**2 * var_s, df_k, (1 - w_s) ** 2 * var_k, df_k, lab_se**2, lab_df)
    half = float(stats.t.ppf(0.5 + LEVEL / 2, df)) * math.sqrt(var + lab_se**2)
    return Interval(float(mean - target), half, seeds.margin, seeds.n, df, math.sqrt(var), lab_se)


def noise_upper_bound(seeds: Interval | None, noise_sd: float, noise_df: float, confidence: float) -> float:
    """One run's scatter at its one-sided upper confidence bound, in the measure's units:
    the model's noise level (``noise_df`` degrees of freedom, its spare runs) pooled with
    the verification seeds' variance (n - 1 more), times sqrt(df / chi2_(1-confidence)(df))
    over the pooled df. A GP fitted on a dozen runs can take part of the noise for signal
    (on the pile deck it once put 0.46 deg for a true 1.5), and three seeds that happen
    to agree do not show otherwise: the bound says how noisy the point may still be."""
    df = max(noise_df, 0.0) + (seeds.df if seeds is not None else 0.0)
    if df <= 0 or confidence <= 0:
        return noise_sd
    # the pooled sum of squares over chi2's lower quantile: sqrt(s2 df / chi2_(1-c)(df))
    ss = max(noise_df, 0.0) * noise_sd**2 + (seeds.df * seeds.sd**2 if seeds is not None else 0.0)
    return math.sqrt(ss / float(stats.chi2.ppf(1 - confidence, df)))


def local_noise_inflation(
    seeds: Interval | None, noise_sd: float, noise_df: float = 0.0, confidence: float = 0.0
) -> float:
    """The factor (>= 1) by which the model's posterior sd at the point is widened, the
    larger of two readings over the model's noise level ``noise_sd``:

    * the verification seeds' own sd: one noise level for the whole box is too confident
      where the response is locally noisier;
    * the pooled noise's upper confidence bound (:func:`noise_upper_bound`, with the
      model's ``noise_df`` and the seeds'; ``confidence`` 0 leaves it out): the noise
      level is itself an estimate, poor when few runs are spare.

    The mean's posterior variance near the data scales with the noise variance, so a
    point that may be 1.3x as noisy gets a 1.3x wider interval. Only widens: a test that
    passes must pass on the noisier reading (1.0 without a model noise to compare with)."""
    if not (math.isfinite(noise_sd) and noise_sd > 0):
        return 1.0
    local = seeds.sd / noise_sd if seeds is not None and math.isfinite(seeds.sd) else 1.0
    bound = noise_upper_bound(seeds, noise_sd, noise_df, confidence) / noise_sd
    return max(1.0, local, bound)


def combine(model: Interval, seeds: Interval | None) -> str:
    """The model-based verdict, vetoed by the seeds: 'different' when the seeds' own
    interval lies wholly outside the margin or the model's mean is outside it;
    'undecided' while the seeds are too few to say anything (fewer than 2), and while
    their mean lies outside the margin though their interval reaches inside it: the fresh
    seeds contradict the model, so more of them settle it rather than the model alone
    (the model near a point can carry the offset of the one bed its search runs shared)."""
    if seeds is None:
        return "undecided" if model.verdict != "different" else "different"
    if seeds.lower >= seeds.margin or seeds.upper <= -seeds.margin:
        return "different"
    if model.verdict == "equivalent" and abs(seeds.diff) >= seeds.margin:
        return "undecided"
    return model.verdict


def seeds_for_seed_test(
    diff: float, sd: float, margin: float, power: float = 0.5, lab_se: float = 0.0, lab_df: float = math.inf
) -> int | None:
    """Seeds a seed-based test needs to pass with probability ``power`` if the mean miss is
    ``diff`` and one run's scatter ``sd`` (None: |diff| >= margin, or the lab's own error
    ``lab_se`` leaves no room, so no count will do)."""
    room = margin - abs(diff)
    if room <= 0 or not math.isfinite(sd):
        return None
    zb = float(stats.norm.ppf(power))
    if lab_se > 0 and (float(stats.norm.ppf(0.5 + LEVEL / 2)) + zb) * lab_se >= room:
        return None  # even infinitely many seeds leave the lab's error
    for n in range(2, 10_000):
        var = sd * sd / n
        df = welch_df(var, n - 1, lab_se**2, lab_df)
        if (float(stats.t.ppf(0.5 + LEVEL / 2, df)) + zb) * math.sqrt(var + lab_se**2) < room:
            return n
    return None


def seeds_for_model_test(
    diff: float,
    sd_mean: float,
    noise_sd: float,
    margin: float,
    df: float,
    power: float = 0.5,
    lab_se: float = 0.0,
) -> int | None:
    """More seeds at the point a model-based test needs to pass with probability ``power``:
    each fresh seed there adds 1/noise_sd^2 to the precision of the mean (None: |diff| >=
    margin, or the lab's own error ``lab_se`` leaves no room). 0 when the model's interval
    is already narrow enough."""
    room = margin - abs(diff)
    if room <= 0 or not (math.isfinite(sd_mean) and math.isfinite(noise_sd)):
        return None
    want = room / (float(stats.t.ppf(0.5 + LEVEL / 2, max(df, 1))) + float(stats.norm.ppf(power)))
    if lab_se >= want:
        return None
    want = math.sqrt(want**2 - lab_se**2)  # the model's own share of the half-width
    if sd_mean <= want:
        return 0
    return math.ceil(noise_sd**2 * (1 / want**2 - 1 / sd_mean**2))
