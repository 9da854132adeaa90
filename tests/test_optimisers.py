"""Designs, the GP surrogate and the ask/tell optimisers on analytic noisy functions
(unit tests of the search logic; the real-LIGGGHTS campaign is in test_liggghts_campaign)."""

from __future__ import annotations

import numpy as np
import pytest

from calib.designs import full_factorial, latin_hypercube, make_design, one_factor_at_a_time, sobol
from calib.doe import Parameter, Target
from calib.optimisers import GaussianProcess, SurrogateOptimiser, TrialAndError, out_of_reach_text
from calib.stats import anova_from_stats, compare, f_test

MU = Parameter("mu_r", "sand_sand.rolling_friction", bounds=(0.0, 1.0))
E = Parameter("E", "material.youngs_modulus_Pa", bounds=(1e6, 1e7), scale="log")
RR = Parameter("rr", "sand_sand.rolling_friction", levels=["off", 0.12, 0.2])


def test_designs():
    assert len(full_factorial([MU, RR], levels=3)) == 9
    lhs = latin_hypercube([MU, E], 8, seed=1)
    assert len(lhs) == 8 and all(1e6 <= p["E"] <= 1e7 for p in lhs)
    # a Latin hypercube puts one point in each of the 8 strata of every parameter
    assert sorted(int(p["mu_r"] * 8) for p in lhs) == list(range(8))
    assert len(sobol([MU, E], 5)) == 5
    oat = one_factor_at_a_time([MU, RR])
    assert oat[0] == {"mu_r": 0.5, "rr": 0.12} and {"mu_r": 0.5, "rr": "off"} in oat
    assert make_design("table", [MU], rows=[{"mu_r": 0.1}]) == [{"mu_r": 0.1}]


def test_gp_separates_noise_from_trend():
    rng = np.random.default_rng(0)
    X = rng.random((40, 1))
    y = 15 + 25 * X[:, 0] + rng.normal(0, 1.5, 40)
    gp = GaussianProcess(X, y)
    mu, sd = gp.predict(np.array([[0.5]]))
    assert mu[0] == pytest.approx(27.5, abs=1.2)
    assert 0.8 < gp.noise_sd < 2.5  # it learned the run-to-run noise instead of chasing it
    assert sd[0] < 1.0


def noisy_pile(rng):
    return lambda p: 15 + 25 * p["mu_r"] + rng.normal(0, 1.5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_surrogate_declares_a_point_that_verifies(seed):
    rng = np.random.default_rng(100 + seed)
    f = noisy_pile(rng)
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5)
    # up to 24 verification seeds: 1.5 deg of scatter against a 1 deg margin needs 12-24
    opt = SurrogateOptimiser([MU], [target], tolerance=2.0, verify=3, max_verify=24, seed=seed)
    for p in latin_hypercube([MU], 4, seed=seed):
        opt.tell(p, {"angle": f(p)})
    # the declaration is an equivalence test (the 90 % CI of the verified mean within the
    # margin, 2 x 0.5 deg): with 1.5 deg of seed scatter it takes more seeds than the
    # old band did, and the declared point is that much closer to the target
    while opt.declared is None and opt.runs < 100:
        for a in opt.ask(2):
            for _ in range(a.replicates):
                opt.tell(a.point, {"angle": f(a.point)})
    assert opt.declared is not None, "no declaration within 100 runs"
    true = 15 + 25 * opt.declared.point["mu_r"]
    assert abs(true - 26.0) < target.margin(2.0) == 1.0
    assert opt.declared.runs_used <= 100
    last = opt.verifications[-1]
    assert last["verdict"] == "equivalent" and last["seeds"] >= 3


def test_surrogate_stops_early_when_the_target_is_out_of_reach():
    # a draught that barely responds to the searched parameters sits far below its target
    # (as ucgul2020 at reduced scale: ~3.2 kN against 5.5 kN): stop, say so, spend no budget
    rng = np.random.default_rng(3)
    target = Target("draught", "draught_N", "default", 5500.0, 330.0, 3)
    opt = SurrogateOptimiser([MU, E], [target], tolerance=2.0, verify=2, seed=0)
    f = lambda p: 3100 + 200 * p["mu_r"] + rng.normal(0, 300)  # noqa: E731
    for p in latin_hypercube([MU, E], 5, seed=0):
        opt.tell(p, {"draught": f(p)})
    while opt.out_of_reach is None and opt.runs < 30:
        asks = opt.ask(2)
        assert asks or opt.out_of_reach is not None, "asked nothing without saying why"
        for a in asks:
            for _ in range(a.replicates):
                opt.tell(a.point, {"draught": f(a.point)})
    assert opt.out_of_reach is not None and opt.runs <= 10 and opt.declared is None
    assert opt.out_of_reach["target"] == "draught" and opt.out_of_reach["model_range"][1] < 4000
    assert "out of reach" in out_of_reach_text(opt.out_of_reach)
    assert opt.ask(2) == []
    # a store written before the margin's key was renamed ("band") reads the same
    old = {("band" if k == "margin" else k): v for k, v in opt.out_of_reach.items()}
    assert out_of_reach_text(old) == out_of_reach_text(opt.out_of_reach)


@pytest.mark.parametrize("seed", [0, 3])
def test_a_reachable_target_is_not_called_out_of_reach(seed):
    # a response whose best point sits at the margin's edge (2 of 2), in noise as large as
    # the lab's sd: the old edge (mean +- 2 of the trend-fixed sd, against the band)
    # stopped seed 3 here, and 79 % of such campaigns in a campaign-loop harness; the new
    # one 2 of 40 there
    rng = np.random.default_rng(5000 + seed)
    target = Target("y", "angle_deg", "default", 0.0, 1.0, 3)
    opt = SurrogateOptimiser([MU], [target], tolerance=2.0, verify=2, seed=seed)
    f = lambda p: 2.0 + 3 * (p["mu_r"] - 0.5) ** 2 + rng.normal(0, 1.0)  # noqa: E731
    for p in latin_hypercube([MU], 4, seed=seed):
        opt.tell(p, {"y": f(p)})
    while opt.runs < 16 and opt.out_of_reach is None and opt.declared is None:
        asks = opt.ask(1)
        if not asks:
            break
        for a in asks:
            for _ in range(a.replicates):
                opt.tell(a.point, {"y": f(a.point)})
    assert opt.out_of_reach is None


def test_trial_and_error_moves_one_factor_and_stops_inside():
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5)
    p = Parameter("mu_r", "x", bounds=(0.0, 1.0), start=0.1, step=0.2)
    opt = TrialAndError([p], [target], tolerance=2.0)
    for _ in range(30):
        asks = opt.ask(1)
        if not asks:
            break
        opt.tell(asks[0].point, {"angle": 15 + 25 * asks[0].point["mu_r"]})
    assert opt.declared is not None
    # one run inside the band is a candidate, not a verified calibration, and says so
    from calib.best import declaration_json

    assert opt.declared.verified is False and declaration_json(opt.declared)["verified"] is False
    assert abs(15 + 25 * opt.declared.point["mu_r"] - 26) <= 1.0


@pytest.mark.parametrize("tolerance", [0.3, 2.5])
def test_trial_and_error_declares_inside_the_targets_own_margin(tolerance):
    # a stated tolerance is the margin: 2 x sd = 1.0 used to decide "inside" whatever it
    # said, so a tolerance of 0.3 declared runs up to 1.0 off and 2.5 kept searching
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5, tolerance=tolerance)
    p = Parameter("mu_r", "x", bounds=(0.0, 1.0), start=0.1, step=0.2)
    opt = TrialAndError([p], [target], tolerance=2.0)
    seen = []
    for _ in range(60):
        asks = opt.ask(1)
        if not asks:
            break
        angle = 15 + 25 * asks[0].point["mu_r"]
        seen.append(abs(angle - 26))
        opt.tell(asks[0].point, {"angle": angle})
    assert opt.declared is not None
    assert seen[-1] <= tolerance
    # no earlier run inside the margin was passed over
    assert all(miss > tolerance for miss in seen[:-1])


def test_failed_runs_are_data():
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5)
    opt = SurrogateOptimiser([MU], [target], seed=0)
    opt.tell({"mu_r": 0.0}, None)
    assert opt.runs == 1 and opt.ask(1)


def test_stats_from_summaries():
    F, p = f_test(6.1, 10, 2.9, 10)
    assert F == pytest.approx((6.1 / 2.9) ** 2) and p < 0.05
    c = compare([56.0, 50.0, 62.0, 58.0, 55.0], 57.3, 2.9, 5)
    assert 0.05 < c.welch_p <= 1.0
    F2, p2 = anova_from_stats([(10, 1, 5), (20, 1, 5)])
    assert p2 < 1e-6 and F2 > 100


def test_surrogate_settings_override_and_are_checked():
    import pytest

    from calib.optimisers import SurrogateSettings, make_optimiser

    s = SurrogateSettings.from_mapping({"declare_band_fraction": 0.5, "length_scale_bounds": [0.1, 2]})
    assert s.declare_band_fraction == 0.5 and s.length_scale_bounds == (0.1, 2.0)
    assert s.candidates == SurrogateSettings().candidates
    with pytest.raises(KeyError, match="declare_fraction"):
        SurrogateSettings.from_mapping({"declare_fraction": 0.5})
    with pytest.raises(TypeError, match="candidates"):
        SurrogateSettings.from_mapping({"candidates": "many"})
    opt = make_optimiser("surrogate", [], [], 2.0, 1, 3, 0, {"restarts": 1})
    assert opt.settings.restarts == 1


@pytest.mark.parametrize("rule", ["seeds", "model"])
def test_a_noisier_model_needs_more_verification_seeds_never_fewer(rule):
    # the same true response, seed scatter 0.3 against 1.5 deg: the noisy model must
    # grow its verification (or fail it), where the quiet one is settled with 3 seeds
    from calib.optimisers import SurrogateSettings

    def seeds_used(noise: float) -> tuple[str, int]:
        rng = np.random.default_rng(0)
        target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5)
        opt = SurrogateOptimiser(
            [MU],
            [target],
            tolerance=2.0,
            verify=3,
            max_verify=12,
            seed=0,
            settings=SurrogateSettings(equivalence=rule),
        )
        f = lambda x: 15 + 25 * x + rng.normal(0, noise)  # noqa: E731
        for x in (0.1, 0.3, 0.6, 0.9):
            opt.tell({"mu_r": x}, {"angle": f(x)})
        point = {"mu_r": 0.44}  # 15 + 25 x 0.44 = 26 deg: on target
        opt._verifying, opt._verify_start, opt._verify_target = point, opt.runs, 3
        while True:
            asks = opt.ask(1)
            if not asks or asks[0].phase != "verify":
                return opt.verifications[-1]["verdict"], opt.verifications[-1]["seeds"]
            for _ in range(asks[0].replicates):
                opt.tell(point, {"angle": f(point["mu_r"])})

    quiet, noisy = seeds_used(0.3), seeds_used(1.5)
    assert quiet == ("equivalent", 3)
    assert noisy[1] > 3 or noisy[0] != "equivalent"


def test_best_guess_is_the_models_choice_not_the_luckiest_run():
    # angle = 20 + 20 mu_r + noise (sd 1.5); target 24 -> mu_r 0.2. One run far from 0.2
    # (mu_r 0.45, true 29) came out at 24.0 by luck: the best single run, not the best point
    rng = np.random.default_rng(3)
    p = Parameter("mu_r", "mu_r", bounds=(0.0, 0.5))
    t = Target("a", "angle_deg", "c", 24.0, 0.5, 5)
    opt = SurrogateOptimiser([p], [t], replicates=1, verify=3, seed=0)
    for x in np.linspace(0.0, 0.5, 11):
        opt.tell({"mu_r": float(x)}, {"a": 20 + 20 * x + rng.normal(0, 1.5)})
    opt.tell({"mu_r": 0.45}, {"a": 24.0})
    guess = opt.best_guess()
    assert guess is not None and abs(guess["mu_r"] - 0.2) <= 0.05


def test_a_known_cost_picks_the_cheap_one_of_equally_good_points():
    """Where one parameter moves the target and the other only the cost (ucgul2020's
    restitution sets the time step, not the draught), the search asks the cheap end,
    and without a slack it asks what it always asked."""
    from calib.optimisers import SurrogateSettings

    mu2 = Parameter("e", "sand_sand.restitution", bounds=(0.1, 0.7))
    target = Target("draught", "draught_N", "default", 30.0, 1.0, 3)

    def run(slack):
        rng = np.random.default_rng(3)
        settings = SurrogateSettings(cost_loss_slack=slack)
        opt = SurrogateOptimiser([MU, mu2], [target], tolerance=2.0, verify=0, seed=0, settings=settings)
        opt.cost = lambda p: 1.0 / p["e"] ** 2  # a stiffer unloading spring: a shorter step
        for p in latin_hypercube([MU, mu2], 6, seed=0):
            opt.tell(p, {"draught": 15 + 25 * p["mu_r"] + rng.normal(0, 0.3)})
        return opt.ask(1)[0].point

    cheap, plain = run(0.5), run(0.0)
    assert cheap["e"] > 0.6 and abs(15 + 25 * cheap["mu_r"] - 30) < 2.0
    assert plain["e"] < 0.6  # the plain order: the cost does not decide


def test_equivalence_to_the_material_folds_the_labs_error_into_every_test():
    from calib.optimisers import SurrogateSettings

    rng = np.random.default_rng(101)
    f = noisy_pile(rng)
    # 0.5 deg of lab sd over 5 tests: 0.22 deg of standard error against a 1 deg margin
    target = Target("angle", "angle_deg", "default", 26.0, 0.5, 5)
    settings = SurrogateSettings.from_mapping({"equivalent_to": "material"})
    opt = SurrogateOptimiser(
        [MU], [target], tolerance=2.0, verify=3, max_verify=30, seed=1, settings=settings
    )
    for p in latin_hypercube([MU], 4, seed=1):
        opt.tell(p, {"angle": f(p)})
    while opt.declared is None and opt.runs < 120:
        for a in opt.ask(2):
            for _ in range(a.replicates):
                opt.tell(a.point, {"angle": f(a.point)})
    assert opt.verifications, "no verification was started"
    assert all(v["targets"]["angle"]["lab_se"] == pytest.approx(0.5 / 5**0.5) for v in opt.verifications)
    with pytest.raises(TypeError, match="equivalent_to"):
        SurrogateSettings.from_mapping({"equivalent_to": "truth"})


def test_a_stated_tolerance_scales_a_targets_misses_not_the_labs_sd():
    """Two targets missed by their own margins weigh alike: a 1 deg tolerance on a 0.18 deg
    lab sd no longer makes a 0.5 deg miss count 7.7 z (59 in the squared loss)."""
    from calib.objectives import objective
    from calib.space import Target

    tight = Target("a", "angle_deg", "lift", 30.0, 0.18, 5, tolerance=1.0, k=2.0)
    plain = Target("b", "draught_N", "lift", 40.0, 2.0, 3, k=2.0)
    assert tight.miss_scale == 0.5 and plain.miss_scale == 2.0  # tolerance/k; sd without one
    # each missed by half its margin: z 1 apiece
    assert objective({"a": 30.5, "b": 42.0}, [tight, plain]) == pytest.approx(1.0)
    # a target built outside a doe (no k) keeps the lab's sd
    assert Target("c", "angle_deg", "lift", 30.0, 0.18, 5, tolerance=1.0).miss_scale == 0.18


def test_load_doe_gives_each_target_the_does_k():
    from calib.doe import load_doe
    from calib.resources import cases_dir

    doe = load_doe(cases_dir() / "katinas2025" / "doe_aor.yaml")
    (t,) = doe.targets
    assert t.k == doe.tolerance and t.miss_scale == pytest.approx(1.0 / doe.tolerance)
