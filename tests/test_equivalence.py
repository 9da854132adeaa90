"""The declaration's equivalence test (calib.optimisers.equivalence) against its formulas,
and the model-based rule on an analytic noisy response."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from calib.doe import Parameter, Target
from calib.optimisers import GaussianProcess, SurrogateOptimiser, SurrogateSettings
from calib.optimisers.equivalence import (
    Interval,
    between_bed_variance,
    combine,
    local_noise_inflation,
    model_interval,
    noise_upper_bound,
    seed_interval,
    shared_bed_interval,
    welch_df,
)


def test_seed_interval_is_students_t_on_the_seeds():
    ys = np.array([21.0, 22.5, 23.0, 22.0, np.nan])  # a run without a value is no evidence
    iv = seed_interval(ys, 22.0, 1.0)
    assert iv is not None and iv.n == 4 and iv.df == 3
    v = ys[:4]
    half = stats.t.ppf(0.95, 3) * v.std(ddof=1) / 2
    assert iv.diff == pytest.approx(v.mean() - 22.0) and iv.half == pytest.approx(half)
    assert seed_interval(np.array([22.0]), 22.0, 1.0) is None


def test_verdicts_and_seeds_needed():
    assert Interval(0.1, 0.5, 1.0, 5, 4, 1.0).verdict == "equivalent"
    assert Interval(0.6, 0.5, 1.0, 5, 4, 1.0).verdict == "undecided"
    assert Interval(1.2, 0.1, 1.0, 5, 4, 1.0).verdict == "different"
    # seeds needed: the least n whose t-interval, t(0.95, n - 1) sd / sqrt(n), fits in the
    # room margin - |diff| = 0.5 left by the mean
    need = Interval(0.5, 0.9, 1.0, 3, 2, 1.5).seeds_needed()
    half = lambda n: stats.t.ppf(0.95, n - 1) * 1.5 / math.sqrt(n)  # noqa: E731
    assert need is not None and half(need) < 0.5 <= half(need - 1)
    assert Interval(1.5, 0.1, 1.0, 3, 2, 1.5).seeds_needed() is None


def test_the_model_interval_pays_for_its_fitted_terms():
    a = model_interval(22.3, 0.3, 22.0, 1.0, n_runs=20, n_hyper=5)
    b = model_interval(22.3, 0.3, 22.0, 1.0, n_runs=7, n_hyper=5)
    assert a.half == pytest.approx(stats.t.ppf(0.95, 15) * 0.3)
    assert b.half > a.half and b.df == 2


def test_beds_that_scatter_weigh_the_search_model_against_the_seeds_level():
    # seeds scatter 1.0 (bed and run), one run on one bed 0.5: the beds' own variance 0.75
    seeds = seed_interval(np.array([24.0, 25.0, 26.0]), 26.0, 1.0)
    assert seeds is not None and seeds.sd == pytest.approx(1.0)
    assert between_bed_variance(seeds, 0.5) == pytest.approx(0.75)
    assert between_bed_variance(seeds, 1.2) == 0.0  # seeds no noisier than one bed's runs
    assert between_bed_variance(None, 0.5) == 0.0
    # the search model says 26.2 +- 0.1 on its one bed; the seeds' level is 25.0
    iv = shared_bed_interval(26.2, 0.1, 1, seeds, 26.0, 0.75)
    var_s, var_k = 0.01 + 0.75, 1.0 / 3
    w = (1 / var_s) / (1 / var_s + 1 / var_k)
    assert iv.diff == pytest.approx(w * 0.2 + (1 - w) * -1.0)
    assert iv.sd == pytest.approx(math.sqrt(1 / (1 / var_s + 1 / var_k)))
    # the seeds' level pulls the mean off the shared bed's reading, and the interval is
    # wider than the search model's own
    assert iv.diff < 0 and iv.half > 0.1
    # two search beds halve the offset's variance: the model counts for more
    two = shared_bed_interval(26.2, 0.1, 2, seeds, 26.0, 0.75)
    assert two.diff > iv.diff
    # more seeds at the same level: their word wins
    many = seed_interval(np.array([24.0, 25.0, 26.0] * 4), 26.0, 1.0)
    assert abs(shared_bed_interval(26.2, 0.1, 1, many, 26.0, 0.75).diff - many.diff) < abs(
        iv.diff - seeds.diff
    )


def test_the_campaign_tells_the_bed_of_each_run():
    # a search on seed 1's bed whose offset (+1.5) the seeds (fresh beds) do not share
    rng = np.random.default_rng(0)
    t = Target("y", "angle_deg", "default", 26.0, 0.5, 5, tolerance=1.0)
    opt = SurrogateOptimiser([Parameter("x", "x", bounds=(0.0, 1.0))], [t], verify=3, seed=0)
    opt.search_beds = 1
    for x in np.linspace(0.05, 0.95, 10):
        opt.tell({"x": float(x)}, {"y": 15 + 25 * x + 1.5 + rng.normal(0, 0.3)}, bed=1)
    opt._verifying = {"x": 0.44}
    for seed in (501, 502, 503):
        opt.tell({"x": 0.44}, {"y": 26 + rng.normal(0, 1.5)}, bed=seed)
    assert opt._fit()
    seeds = seed_interval(np.array([v["y"] for _, v in opt.obs[-3:]]), 26.0, 1.0)
    assert opt._beds[-3:] == [501, 502, 503] and opt._beds[0] == 1
    gp, run_sd, n_beds = opt._search_model(t)
    # the run noise comes from the search bed's runs alone: well under the seeds' scatter
    assert len(gp.y) == 10 and n_beds == 1 and run_sd < 0.6 < seeds.sd
    iv, between_sd = opt._shared_bed_evidence(t, seeds, 0.0, math.inf)
    assert between_sd > 0.5
    # the search bed reads 1.5 high at the point; the interval leans to the seeds' level
    assert iv.diff < float(gp.predict(np.array([[0.44]]))[0][0]) - 26.0
    # the seeds' level decides how many more a look asks for: one near the target needs
    # fewer than one near the margin, which may need more than max_verify (None)
    u = opt.u(opt._verifying)
    near = seed_interval(np.array([25.0, 26.0, 27.0]), 26.0, 1.0)
    edge = seed_interval(np.array([25.6, 26.6, 27.6]), 26.0, 1.0)
    n_near = opt._shared_bed_plan(t, u, near, 3, 1.0, 0.0, math.inf)
    n_edge = opt._shared_bed_plan(t, u, edge, 3, 1.0, 0.0, math.inf)
    assert n_near is not None and 3 < n_near <= opt.max_verify
    assert n_edge is None or n_edge > n_near
    opt.search_beds = 0  # a pile: nothing shared, the model over every run stands
    assert opt._shared_bed_evidence(t, seeds, 0.0, math.inf) is None


def test_the_seeds_veto_a_model_that_smooths_over_a_miss():
    model = model_interval(22.1, 0.2, 22.0, 1.0, 20, 5)  # the model: equivalent
    assert model.verdict == "equivalent"
    far = seed_interval(np.array([24.0, 24.3, 23.8, 24.1]), 22.0, 1.0)  # the seeds: 2 deg off
    near = seed_interval(np.array([21.0, 23.5, 22.4]), 22.0, 1.0)
    assert combine(model, far) == "different"
    assert combine(model, near) == "equivalent"
    assert combine(model, None) == "undecided"
    # seeds whose mean is outside the margin but whose interval reaches in: more seeds,
    # not the model's word
    split = seed_interval(np.array([22.2, 24.4, 23.1]), 22.0, 1.0)
    assert split is not None and split.diff > 1.0 > split.lower
    assert combine(model, split) == "undecided"


def test_seeds_noisier_than_the_model_widen_its_interval_and_never_narrow_it():
    noisy = seed_interval(np.array([20.0, 23.0, 26.0]), 22.0, 4.0)  # sd 3.0
    quiet = seed_interval(np.array([22.0, 22.1, 21.9]), 22.0, 4.0)
    assert local_noise_inflation(noisy, 1.5) == pytest.approx(2.0)
    assert local_noise_inflation(quiet, 1.5) == 1.0
    assert local_noise_inflation(None, 1.5) == 1.0
    assert local_noise_inflation(noisy, 0.0) == 1.0  # no model noise to compare with


def test_a_noise_level_from_few_spare_runs_is_taken_at_its_upper_bound():
    # the case that declared falsely on LIGGGHTS (pile_two, optimiser seed 3, 12 runs):
    # the GP put the angle's noise at 0.46 deg on 5 spare runs, three seeds scattered
    # 0.44, the point's true scatter was 1.5. Pooled over 7 df, the 90 % bound is 1.57x
    seen = seed_interval(np.array([22.0, 22.44, 22.88]), 22.0, 1.0)  # sd 0.44
    assert seen is not None
    pooled = math.sqrt((5 * 0.46**2 + 2 * 0.44**2) / 7)
    bound = noise_upper_bound(seen, 0.46, 5, 0.9)
    assert bound == pytest.approx(pooled * math.sqrt(7 / stats.chi2.ppf(0.1, 7)))
    assert local_noise_inflation(seen, 0.46, 5, 0.9) == pytest.approx(bound / 0.46)
    assert bound / 0.46 > 1.5
    assert local_noise_inflation(seen, 0.46) == 1.0  # the seeds' sd alone would not widen
    # a noise level from many spare runs is known well: the bound is close to it
    assert noise_upper_bound(seen, 0.46, 60, 0.9) < 1.2 * 0.46
    # a locally noisier point still widens by its seeds' own ratio
    noisy = seed_interval(np.array([20.0, 23.0, 26.0]), 22.0, 4.0)  # sd 3.0
    assert local_noise_inflation(noisy, 1.5, 60, 0.9) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="local_noise_confidence"):
        SurrogateSettings(local_noise_confidence=1.0)


def test_a_locally_noisier_response_gets_a_wider_verdict():
    # noise 1.0 over most of the box but 3.0 near the target: the recorded test must show
    # the widening and use the seeds' scatter
    mu = Parameter("mu_r", "x", bounds=(0.0, 1.0))
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5, tolerance=1.0)
    rng = np.random.default_rng(3)

    def f(x: float) -> float:
        return 15 + 25 * x + rng.normal(0, 3.0 if abs(x - 0.44) < 0.1 else 1.0)

    opt = SurrogateOptimiser(
        [mu], [target], verify=3, max_verify=12, seed=0, settings=SurrogateSettings(equivalence="model")
    )
    for x in np.linspace(0.0, 1.0, 9):
        opt.tell({"mu_r": float(x)}, {"angle": f(float(x))})
    while not opt.verifications and opt.runs < 60:
        for a in opt.ask(1):
            for _ in range(a.replicates):
                opt.tell(a.point, {"angle": f(a.point["mu_r"])})
    rec = opt.verifications[0]["targets"]["angle"]
    assert rec["noise_inflation"] >= max(1.0, rec["sd"] / rec["model_noise_sd"])
    assert rec["noise_inflation"] > 1.0


def test_mean_sd_is_wider_than_the_fixed_trend_predict():
    rng = np.random.default_rng(0)
    X = rng.random((15, 1))
    gp = GaussianProcess(X, 15 + 25 * X[:, 0] + rng.normal(0, 1.5, 15))
    _, sd_fixed = gp.predict(np.array([[0.5], [1.2]]))
    _, sd = gp.mean_sd(np.array([[0.5], [1.2]]))
    assert np.all(sd > sd_fixed) and sd[1] > sd[0]  # extrapolation is less certain
    assert gp.fitted_terms == 5


@pytest.mark.parametrize("seed", [0, 1])
def test_the_model_rule_declares_on_fewer_seeds_and_still_verifies(seed):
    # angle = 15 + 25 mu_r + noise 1.5; target 26 +- 1.0: the seeds alone need ~10 seeds,
    # the model reads the nearby runs as evidence too
    mu = Parameter("mu_r", "x", bounds=(0.0, 1.0))
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5, tolerance=1.0)

    def run(rule: str) -> SurrogateOptimiser:
        rng = np.random.default_rng(100 + seed)
        opt = SurrogateOptimiser(
            [mu], [target], verify=3, max_verify=12, seed=seed, settings=SurrogateSettings(equivalence=rule)
        )
        for x in (0.1, 0.5, 0.9):
            opt.tell({"mu_r": x}, {"angle": 15 + 25 * x + rng.normal(0, 1.5)})
        while opt.declared is None and opt.runs < 60:
            for a in opt.ask(1):
                for _ in range(a.replicates):
                    opt.tell(a.point, {"angle": 15 + 25 * a.point["mu_r"] + rng.normal(0, 1.5)})
        return opt

    model = run("model")
    assert model.declared is not None and model.verifications[-1]["evidence"] == "model"
    assert abs(15 + 25 * model.declared.point["mu_r"] - 26.0) < 1.0
    seeds = run("seeds")
    assert seeds.declared is None or model.declared.runs_used <= seeds.declared.runs_used


def test_an_unknown_rule_is_refused():
    with pytest.raises(TypeError, match="seeds, model"):
        SurrogateSettings.from_mapping({"equivalence": "vibes"})


def test_the_labs_own_error_makes_a_welch_interval():
    from calib.optimisers.equivalence import lab_error, seeds_for_seed_test

    ys = np.array([21.0, 22.5, 23.0, 22.0])
    se_lab, df_lab = lab_error(0.9, 3)
    assert se_lab == pytest.approx(0.9 / math.sqrt(3)) and df_lab == 2
    plain, welch = seed_interval(ys, 22.0, 2.0), seed_interval(ys, 22.0, 2.0, se_lab, df_lab)
    var = ys.var(ddof=1) / 4
    df = (var + se_lab**2) ** 2 / (var**2 / 3 + se_lab**4 / 2)
    assert welch_df(var, 3, se_lab**2, 2) == pytest.approx(df) and welch.df == pytest.approx(df)
    assert welch.half == pytest.approx(stats.t.ppf(0.95, df) * math.sqrt(var + se_lab**2))
    assert welch.half > plain.half and welch.diff == plain.diff
    # a margin the lab's own error fills: no number of seeds will show it
    assert seeds_for_seed_test(0.0, 1.0, 0.5, lab_se=0.5) is None
    assert seeds_for_seed_test(0.0, 1.0, 0.5) is not None


@pytest.mark.parametrize("material, most", [(False, 0.30), (True, 0.06)])
def test_equivalence_to_the_material_holds_its_rate_where_the_reported_mean_does_not(material, most):
    # the lab's mean of 3 tests scatters about the material's true mean; a simulation whose
    # true mean sits at the margin's edge from the material's is declared equivalent at
    # what rate? Taking the reported mean as exact: about 22 % (review of 2026-12-24), not 5
    from calib.optimisers.equivalence import lab_error

    rng = np.random.default_rng(7)
    sd, n_lab, margin, n_sim, trials = 1.0, 3, 1.0, 10, 4000
    declared = 0
    for _ in range(trials):
        lab = rng.normal(0.0, sd, n_lab)
        se, df = lab_error(float(lab.std(ddof=1)), n_lab) if material else (0.0, math.inf)
        sims = rng.normal(margin, sd, n_sim)
        iv = seed_interval(sims, float(lab.mean()), margin, se, df)
        declared += iv.verdict == "equivalent"
    rate = declared / trials
    assert rate <= most, rate
    if not material:
        assert rate > 0.10, rate  # the fault this option is for
