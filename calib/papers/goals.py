"""The reduced-scale goals of each paper flow (docs/papers.md, "Goals"), checked against a
comparison's numbers: each goal is met, missed, open (not run far enough to tell) or not
measurable (the paper prints nothing to hold calib against).

Only numbers decide a verdict; why a goal is missed is for the comparison's text and
docs/papers.md to say."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from scipy.stats import t as student_t

MET, MISSED, OPEN, UNMEASURABLE = "met", "missed", "open", "not measurable"


@dataclass(frozen=True)
class Goal:
    """One goal: what is asked (with its threshold and units), what calib has, the verdict."""

    goal: str
    value: str
    verdict: str

    def as_json(self) -> dict[str, str]:
        return asdict(self)


@dataclass(frozen=True)
class GoalSettings:
    """The goals' thresholds."""

    band_confidence: float = 0.90  # a mean meets a band when this two-sided interval lies inside it
    kure_wing0_sd_of_measured: float = 1.0  # wing 0 within the measured mean ± this many sd
    kure_min_verified_seeds: int = 5
    kure_welch_alpha: float = 0.05
    kure_wings_passing: int = 2  # of wings 1-3
    kure_sign_resolution_se: float = 2.0  # a change inside this many standard errors tells no sign
    katinas_aor_tolerance_deg: float = 0.5
    katinas_draught_tolerance_pct: float = 15.0
    katinas_min_spearman: float = 0.6
    ucgul_test11_tolerance_pct: float = 5.0
    ucgul_tests_mean_error_pct: float = 20.0  # tests 1-10 (not measurable from the paper's tables)
    ucgul_trend_tolerance_pp: float = 10.0
    ucgul_max_furrow_error_pct: float = 25.0


GOALS = GoalSettings()


def _verdict(ok: bool) -> str:
    return MET if ok else MISSED


def _every(verdicts: list[str], total: int) -> str:
    """A goal on every item, from the run items' band verdicts: missed once one item's
    interval lies wholly outside its band, met once all ``total`` are run and met, open
    otherwise (some not run, or a mean too noisy to tell, e.g. one seed)."""
    if MISSED in verdicts:
        return MISSED
    return MET if verdicts and len(verdicts) == total and all(v == MET for v in verdicts) else OPEN


def _t(confidence: float, dof: int) -> float:
    """Student's t quantile of a two-sided interval with ``dof`` degrees of freedom: 1.895
    for 0.90 and 7 (eight seeds), 6.314 for two seeds; infinite below one degree."""
    return float(student_t.ppf(0.5 + confidence / 2, dof)) if dof >= 1 else math.inf


def _spread(mean: float, sd: float | None, n: int, scatter: dict | None) -> tuple[float | None, int]:
    """(seed-to-seed sd in the mean's unit, its degrees of freedom) of one item: the flow's
    pooled scatter (:func:`calib.papers.common.seed_scatter`) where it has one, else the
    item's own sd over its ``n`` seeds; (None, 0) for one seed with neither."""
    if scatter:
        return scatter["cv"] * abs(mean), int(scatter["dof"])
    return (sd, n - 1) if sd is not None and n > 1 else (None, 0)


def _half(mean: float, sd: float | None, n: int, confidence: float, scatter: dict | None = None) -> float:
    """Half-width of the mean's two-sided interval at ``confidence``: t x sd / sqrt n,
    from :func:`_spread`; infinite when nothing tells the seed-to-seed scatter."""
    sd_seed, dof = _spread(mean, sd, n, scatter)
    return _t(confidence, dof) * sd_seed / math.sqrt(n) if sd_seed is not None and n >= 1 else math.inf


def _in_band(
    mean: float,
    sd: float | None,
    n: int,
    lo: float,
    hi: float,
    confidence: float,
    scatter: dict | None = None,
) -> str:
    """Met when the mean's interval (:func:`_half`) lies inside [lo, hi], missed when it
    lies wholly outside, open otherwise: a noisy mean inside the band may not be."""
    return _interval_verdict(mean, _half(mean, sd, n, confidence, scatter), lo, hi)


def _interval_verdict(x: float, half: float, lo: float, hi: float) -> str:
    if lo <= x - half and x + half <= hi:
        return MET
    if x + half < lo or x - half > hi:
        return MISSED
    return OPEN


def _within_pct(
    mean: float,
    sd: float | None,
    n: int,
    ref: float,
    tol_pct: float,
    confidence: float,
    scatter: dict | None = None,
) -> str:
    """:func:`_in_band` on ``ref`` ± ``tol_pct`` %."""
    return _in_band(mean, sd, n, ref * (1 - tol_pct / 100), ref * (1 + tol_pct / 100), confidence, scatter)


def _tally(verdicts: list[str]) -> str:
    return f"{verdicts.count(MET)} within, {verdicts.count(MISSED)} outside, {verdicts.count(OPEN)} undecided"


def _interval(
    mean: float, sd: float | None, n: int, confidence: float, fmt: str, unit: str, scatter: dict | None = None
) -> str:
    half = _half(mean, sd, n, confidence, scatter)
    if not math.isfinite(half):
        return f"{mean:{fmt}}{unit} (n = {n}: no interval)"
    return f"{mean:{fmt}} ± {half:{fmt}}{unit} ({100 * confidence:.0f} %, n = {n}{scatter_text(scatter)})"


def scatter_text(scatter: dict | None) -> str:
    """', seed scatter 1.9 % from test11 (4 degrees of freedom)' (empty without a pooled
    scatter)."""
    if not scatter:
        return ""
    items = scatter["items"]
    where = items[0] if len(items) == 1 else f"the seeds of {len(items)} items"
    return f", seed scatter {100 * scatter['cv']:.1f} % from {where} ({scatter['dof']} degrees of freedom)"


def kure2021_goals(
    d: dict[str, Any], measured_N: float, measured_sd_N: float, s: GoalSettings = GOALS
) -> list[Goal]:
    """Wing 0 calibrated within the measured scatter on enough fresh seeds; wings 1-3
    passing Welch's test; Table 3's one-input trends with the paper's sign (the rolling
    resistance off -> on step excepted: the paper's off runs are 4-6 x the measurement)."""
    lo, hi = (
        measured_N - s.kure_wing0_sd_of_measured * measured_sd_N,
        measured_N + s.kure_wing0_sd_of_measured * measured_sd_N,
    )
    w0, n0 = d.get("wing0_sim_N"), d.get("wing0_verified_seeds", 0)
    goal0 = f"wing 0 within {lo:.1f}-{hi:.1f} N on ≥ {s.kure_min_verified_seeds} verified seeds"
    wings = d.get("wings") or {}
    if w0 is None:
        out = [Goal(goal0, "no point chosen yet", OPEN)]
    else:
        sd0 = (wings.get("0") or {}).get("sim_sd_N")
        verdict = _in_band(w0, sd0, n0, lo, hi, s.band_confidence)
        if verdict == MET and n0 < s.kure_min_verified_seeds:
            verdict = OPEN
        out = [Goal(goal0, _interval(w0, sd0, n0, s.band_confidence, ".1f", " N"), verdict)]
    ps = [wings[w]["welch_p"] for w in ("1", "2", "3") if w in wings]
    goal1 = f"wings 1-3: Welch p > {s.kure_welch_alpha:g} in at least {s.kure_wings_passing} of 3"
    if len(ps) < 3 or any(p is None for p in ps):
        out.append(Goal(goal1, f"{sum(p is not None for p in ps)} of 3 wings validated", OPEN))
    else:
        passing = sum(p > s.kure_welch_alpha for p in ps)
        out.append(
            Goal(
                goal1,
                f"{passing} of 3 (p = {', '.join(f'{p:.3g}' for p in ps)})",
                _verdict(passing >= s.kure_wings_passing),
            )
        )
    out.append(_kure_signs(d, s))
    return out


@dataclass(frozen=True)
class SignSteps:
    """Table 3's one-input steps sorted for the sign goal (each list holds trend names):
    ``excepted`` the rolling off -> on steps, ``unsigned`` those where the paper's change is
    0 % (no sign to match), ``asked`` the rest; ``ran`` the asked ones calib has run,
    ``resolved`` those beyond the resolution in standard errors, ``wrong`` those of them
    against the paper's sign."""

    excepted: list[str]
    unsigned: list[str]
    asked: list[str]
    ran: list[str]
    resolved: list[str]
    wrong: list[str]


def kure_sign_steps(d: dict[str, Any], s: GoalSettings = GOALS) -> SignSteps:
    """Sort a kure2021 comparison's Table 3 trends for the sign goal (:class:`SignSteps`)."""
    rows, trends = d.get("table3") or {}, d.get("trends") or {}

    def off_on(t: dict) -> bool:
        return rows[t["runs"][0]]["rolling"] == "off" and rows[t["runs"][1]]["rolling"] != "off"

    excepted = [k for k, t in trends.items() if off_on(t)]
    unsigned = [k for k, t in trends.items() if k not in excepted and (t.get("paper_pct") or 0.0) == 0.0]
    asked = [k for k in trends if k not in excepted and k not in unsigned]
    ran = [k for k in asked if trends[k]["sim_pct"] is not None]
    resolved = [
        k
        for k in ran
        if trends[k].get("sim_se_pct") is None
        or abs(trends[k]["sim_pct"]) >= s.kure_sign_resolution_se * trends[k]["sim_se_pct"]
    ]
    wrong = [k for k in resolved if (trends[k]["sim_pct"] > 0) != (trends[k]["paper_pct"] > 0)]
    return SignSteps(excepted, unsigned, asked, ran, resolved, wrong)


def _kure_signs(d: dict[str, Any], s: GoalSettings) -> Goal:
    goal = "every Table 3 one-input trend with the paper's sign (rolling off → on excepted)"
    st = kure_sign_steps(d, s)
    value = (
        f"{len(st.ran)} of {len(st.asked)} run; {len(st.resolved)} beyond {s.kure_sign_resolution_se:g} "
        f"standard errors, {len(st.resolved) - len(st.wrong)} of those with the paper's sign"
    )
    left_out = [f"excepted: {k}" for k in st.excepted] + [
        f"no sign in the paper (0 %): {k}" for k in st.unsigned
    ]
    if left_out:
        value += " (" + "; ".join(left_out) + ")"
    if st.wrong:
        return Goal(goal, value, MISSED)
    if st.asked and len(st.resolved) < len(st.asked):
        value += (
            f"; open until the other {len(st.asked) - len(st.resolved)} move beyond their noise "
            "(more seeds of their runs)"
        )
    # no trend asked (the Table 3 replay not run): nothing is shown, so the goal is open
    return Goal(goal, value, MET if st.asked and len(st.resolved) == len(st.asked) else OPEN)


def katinas2025_goals(
    d: dict[str, Any], paper_lift_speed_m_s: float, n_elements: int, s: GoalSettings = GOALS
) -> list[Goal]:
    """The angle of repose at the paper's lift speed within tolerance of the measured one;
    every element's draught within tolerance of the experiment's; Spearman's rho of the
    draughts over all elements."""
    a, speed = d.get("aor_deg"), d.get("aor_lift_speed_m_s")
    m = d["aor_measured_deg"]
    tol = s.katinas_aor_tolerance_deg
    goal = f"angle of repose within {m - tol:.2f}-{m + tol:.2f} deg at the paper's {paper_lift_speed_m_s:g} m/s lift"
    if a is None:
        out = [Goal(goal, "not calibrated yet", OPEN)]
    elif speed is None or abs(speed - paper_lift_speed_m_s) > 1e-9:
        out = [Goal(goal, f"{a:.2f} deg at {speed} m/s, not the paper's speed", OPEN)]
    else:
        n, sd = d.get("aor_n", 0), d.get("aor_sd_deg")
        value = (
            _interval(a, sd, n, s.band_confidence, ".2f", " deg")
            + f", {d.get('aor_sphere_diameter_mm')} mm spheres"
        )
        out = [Goal(goal, value, _in_band(a, sd, n, m - tol, m + tol, s.band_confidence))]
    els = d.get("elements") or {}
    tol = s.katinas_draught_tolerance_pct
    goal = f"every element's draught within ±{tol:g} % of the experiment's"
    run = {k: e for k, e in els.items() if e["sim_draught_N"] is not None}
    if not run:
        out.append(Goal(goal, f"0 of {n_elements} elements run", OPEN))
    else:
        errs = {
            k: 100 * (e["sim_draught_N"] - e["exp_draught_N"]) / e["exp_draught_N"] for k, e in run.items()
        }
        scatter = (d.get("seed_scatter") or {}).get("draught_N")
        verdicts = [
            _within_pct(
                e["sim_draught_N"],
                e.get("sim_draught_sd_N"),
                e.get("sim_n", 1),
                e["exp_draught_N"],
                tol,
                s.band_confidence,
                scatter,
            )
            for e in run.values()
        ]
        worst = max(errs, key=lambda k: abs(errs[k]))
        why = (
            "an interval across the band" + scatter_text(scatter)
            if scatter
            else "one seed each, and no element yet at two to tell the seed scatter by"
        )
        value = (
            f"{len(run)} of {n_elements} run: {_tally(verdicts)} ({why}); "
            f"worst {worst} {errs[worst]:+.1f} % (n = {run[worst].get('sim_n', 1)})"
        )
        out.append(Goal(goal, value, _every(verdicts, n_elements)))
    out.append(_spearman_goal(d, n_elements, s))
    return out


def _spearman_goal(d: dict[str, Any], n_elements: int, s: GoalSettings) -> Goal:
    """Spearman's rho over every element, decided on its published interval: met when
    the interval's low end reaches the threshold, missed when its high end falls short."""
    rho, lim = d.get("spearman_draught"), s.katinas_min_spearman
    goal = f"Spearman's rho ≥ {lim:g} between calib's and the measured draughts over all {n_elements}"
    if rho is None:
        return Goal(goal, "fewer than 3 elements run", OPEN)
    n, ci = d.get("spearman_n", 0), d.get("spearman_draught_ci90")
    value = f"{rho:.2f} over {n}" + (
        f" (90 % interval {ci[0]:+.2f} to {ci[1]:+.2f})" if ci else " (no interval)"
    )
    paper_rho = d.get("spearman_paper_sim_vs_exp_all")
    if paper_rho is not None:  # the yardstick: the goal asks more than the paper's own model gave
        value += f"; the paper's own simulation reaches {paper_rho:+.2f} over {n_elements}"
    if n < n_elements or not ci:
        if ci and ci[1] < lim:  # open, yet not on its way: said, so "open" is not read as "likely"
            value += f"; below the goal so far, {n_elements - n} element(s) still to run"
        return Goal(goal, value, OPEN)
    verdict = MET if ci[0] >= lim else MISSED if ci[1] < lim else OPEN
    return Goal(goal, value, verdict)


def ucgul2020_goals(d: dict[str, Any], s: GoalSettings = GOALS) -> list[Goal]:
    """Test 11's draught within tolerance; tests 1-10's draught errors (not printed by the
    paper); the speed and depth trends within tolerance of the measured ranges (percentage
    points); every test's furrow area within tolerance of the measured one."""
    t11 = d["tests"]["11"]
    scatter = d.get("seed_scatter") or {}
    tol = s.ucgul_test11_tolerance_pct
    goal = f"test 11's draught within {tol:g} % of the measured {t11['measured_draught_N']:.0f} N"
    if t11["sim_draught_N"] is None:
        out = [Goal(goal, "no point chosen yet", OPEN)]
    else:
        m11, sim, sd, n = (
            t11["measured_draught_N"],
            t11["sim_draught_N"],
            t11.get("sim_draught_sd_N"),
            t11.get("sim_n", 1),
        )
        draught_scatter = scatter.get("draught_N")
        value = (
            _interval(sim, sd, n, s.band_confidence, ".0f", " N", draught_scatter)
            + f", {100 * (sim - m11) / m11:+.1f} %"
        )
        out = [Goal(goal, value, _within_pct(sim, sd, n, m11, tol, s.band_confidence, draught_scatter))]
    out.append(
        Goal(
            f"tests 1-10: mean absolute draught error ≤ {s.ucgul_tests_mean_error_pct:g} %",
            "the paper prints measured forces for test 11 only (the others as % of an unprinted total)",
            UNMEASURABLE,
        )
    )
    for key, label in (("speed_trend_pct", "speed"), ("depth_trend_pct", "depth")):
        out.append(_trend_goal(d[key], label, scatter.get("draught_N"), s))
    measured = {t: x for t, x in d["tests"].items() if x["measured_furrow_mm2"]}
    tol = s.ucgul_max_furrow_error_pct
    goal = f"every test's furrow area within {tol:g} % of the measured"
    got = {t: x for t, x in measured.items() if x["sim_furrow_error_pct"] is not None}
    if not got:
        out.append(Goal(goal, f"0 of {len(measured)} tests at a chosen point", OPEN))
    else:
        verdicts = [
            _within_pct(
                x["sim_furrow_mm2"],
                x.get("sim_furrow_sd_mm2"),
                x.get("sim_furrow_n", 1),
                x["measured_furrow_mm2"],
                tol,
                s.band_confidence,
                scatter.get("furrow_area_mm2"),
            )
            for x in got.values()
        ]
        worst = max(got, key=lambda t: got[t]["sim_furrow_error_pct"])
        value = (
            f"{len(got)} of {len(measured)} tests: {_tally(verdicts)}; "
            f"worst test {worst} {got[worst]['sim_furrow_error_pct']:.1f} %"
            + (
                scatter_text(scatter.get("furrow_area_mm2"))
                or "; one seed each and no seed scatter: undecided"
            )
        )
        out.append(Goal(goal, value, _every(verdicts, len(measured))))
    return out


def _trend_goal(trend: dict[str, Any], label: str, scatter: dict | None, s: GoalSettings) -> Goal:
    """A trend of the draught (% from the first test of each pair to the second) within
    the tolerance of the measured range, each pair's interval from its standard error
    (``sim_se``, % points, from the flow's seed scatter) at the t of that scatter."""
    lo, hi = trend["measured"]
    pp = s.ucgul_trend_tolerance_pp
    sim, se = trend["sim"], trend.get("sim_se") or [None] * len(trend["sim"])
    goal = f"{label} trend within ±{pp:g} points of the measured +{lo}-{hi} %"
    if any(x is None for x in sim):
        return Goal(goal, f"{sum(x is not None for x in sim)} of {len(sim)} test pairs run", OPEN)
    t = _t(s.band_confidence, int(scatter["dof"])) if scatter else math.inf
    halves = [t * e if e is not None else math.inf for e in se]
    verdicts = [_interval_verdict(x, h, lo - pp, hi + pp) for x, h in zip(sim, halves, strict=True)]
    value = ", ".join(
        f"{x:+.1f}" + (f" ± {h:.1f}" if math.isfinite(h) else "") + " %"
        for x, h in zip(sim, halves, strict=True)
    )
    value += scatter_text(scatter) if scatter else " (one seed each and no seed scatter: no interval)"
    return Goal(goal, value, _every(verdicts, len(sim)))


def goals_markdown(goals: list[dict[str, str]]) -> list[str]:
    """The goals as a Markdown section (from their JSON form)."""
    out = ["## Goals at reduced scale", "", "| goal | calib | verdict |", "|---|---|---|"]
    out += [f"| {g['goal']} | {g['value']} | {g['verdict']} |" for g in goals]
    return out + ["", "Why a goal is missed, and what is being done about it: docs/papers.md.", ""]
