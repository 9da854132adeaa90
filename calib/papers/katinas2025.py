"""katinas2025 beside calib: the angle-of-repose calibration and Table 3's 14 ripper
elements (draught, energy, ranking and change from Org)."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np

from calib.config import expand, resolve_name
from calib.papers.common import (
    SCALE_NOTE,
    _at,
    _best,
    _finite,
    _mean,
    _msn,
    _p,
    _pct,
    _runs_note,
    _sd,
    _se_of_mean,
    _store,
    column,
    declaration_flags,
    depth_from,
    depth_from_note,
    paper,
    pyplot,
    save_figure,
    seed_scatter,
    side_walls,
    side_walls_note,
    verifications,
    verifications_note,
)
from calib.papers.goals import goals_markdown, katinas2025_goals
from calib.papers.provenance import at_bounds, at_bounds_text, searched_ranges
from calib.space import same_point
from calib.store import STORE_FILE, Store


def _lift_note(a: dict, d: dict[str, Any]) -> str:
    """The paper's lift speed against the one this calibration ran at (from the store),
    and its friction plus rolling resistance against the paper's."""
    speed, best = d["aor_lift_speed_m_s"], d["aor_point"] or {}
    text = f"The paper lifts at {a['lift_speed_m_s']} m/s"
    if isinstance(speed, (int, float)):
        same = abs(speed - a["lift_speed_m_s"]) <= 1e-9
        text += f"; this calibration lifted at {speed:g} m/s" + (
            " (the same)." if same else " (a different speed)."
        )
        if d["aor_sphere_diameter_mm"] is not None:
            text += f" Its spheres are {d['aor_sphere_diameter_mm']:g} mm across."
    else:
        text += "; the store does not say at which speed this calibration lifted."
    mu_s, mu_r = best.get("mu_s"), best.get("mu_r")
    if isinstance(mu_s, (int, float)) and isinstance(mu_r, (int, float)):
        ps, pr = a["calibrated"]["static_friction"], a["calibrated"]["rolling_resistance"]
        word = "higher than" if mu_s + mu_r > ps + pr else "not higher than"
        text += (
            f" Static friction + rolling resistance = {mu_s + mu_r:.2f}, {word} the paper's {ps + pr:.2f}."
        )
    return text


def _calibrated_angles(st: Store) -> tuple[dict | None, list[float]]:
    """The calibrated (or best) point and its angles (deg): that point's runs only, so
    with no point yet there is no calib angle to show."""
    best = _best(st)
    cond = next(iter({r.condition for r in st.records()}), "lift")
    return best, _at(st.records(), best, cond, "angle_deg") if best else []


def _check_angles(check: Path, point: dict | None) -> tuple[list[float], str | None, float]:
    """The angles (deg) of the fresh-pour check (``doe_aor_check.yaml``, run with
    --params-from the calibration) and their summed wall time (min) when its case holds
    ``point``; else [] and why not."""
    st = _store(check)
    off = _not_at(st.get_meta("case") or {}, point)
    if off:
        return [], f"its pours are left out: they ran at {off}", 0.0
    runs = [r for r in st.records() if r.ok and "angle_deg" in r.measures]
    return [float(r.measures["angle_deg"]) for r in runs], None, sum(r.wall_s or 0 for r in runs) / 60


def _not_at(case: dict, point: dict | None) -> str | None:
    """Where the case stored with a campaign departs from the calibrated ``point``
    ('sand_sand.friction = 0.7, not the calibrated 0.6'); None when it holds it."""
    for alias, v in expand(point or {}).items():
        key = resolve_name(alias)
        section, name = key.split(".", 1)
        x = (case.get(section) or {}).get(name)
        if not isinstance(x, (int, float)) or not math.isclose(x, v, rel_tol=1e-6):
            return f"{key} = {x}, not the calibrated {v:.4g}"
    return None


def katinas2025(aor: Path, sandbin: Path | None = None, aor_check: Path | None = None) -> str:
    """katinas2025: the angle-of-repose calibration and Table 3 (14 elements), Markdown."""
    return katinas2025_markdown(katinas2025_data(aor, sandbin, aor_check), sandbin)


def katinas2025_markdown(d: dict[str, Any], sandbin: Path | str | None = None) -> str:
    """The comparison's Markdown from :func:`katinas2025_data`'s numbers; ``sandbin`` only
    names the folder when its elements have not run."""
    p = paper("katinas2025")
    a = p["angle_of_repose"]
    best = d["aor_point"]
    out = [
        "# katinas2025 beside calib",
        "",
        "## Angle of repose",
        "",
        "| | measured | paper simulation | calib |",
        "|---|---|---|---|",
        f"| angle (deg) | {a['measured_deg']} ± {a['measured_sd_deg']} | {a['simulated_deg']} ± "
        f"{a['simulated_sd_deg']} | {_msn(d['aor_deg'], d['aor_sd_deg'], d['aor_n'])} |",
        f"| static friction | | {a['calibrated']['static_friction']} | {_p(best, 'mu_s')} |",
        f"| rolling resistance | | {a['calibrated']['rolling_resistance']} | {_p(best, 'mu_r')} |",
        "",
        f"calib: {d['aor_runs_note']}.{at_bounds_text(d.get('aor_at_bounds') or [])} {_lift_note(a, d)}",
        "",
    ]
    if d.get("aor_n_check"):
        out += [
            f"The angle is over {d['aor_n']} pours at the calibrated point: the calibration's "
            f"{d['aor_n'] - d['aor_n_check']} and {d['aor_n_check']} fresh ones of the check "
            f"(cases/katinas2025/doe_aor_check.yaml; {d['aor_check_wall_min']:.1f} min of LIGGGHTS).",
            "",
        ]
    elif d.get("aor_check_note"):
        out += [f"The check campaign: {d['aor_check_note']}.", ""]
    note = verifications_note(d["aor_verifications"], "deg")
    if note:
        out += [note, ""]
    if not d["elements"]:
        where = f" ({sandbin})" if sandbin is not None else ""
        out += [f"Table 3: the sand bin's 14 elements have not been run{where}.", ""]
    else:
        out += _table3_section(p, d) + _spearman_lines(d)
    return "\n".join(out + goals_markdown(d["goals"]))


def _spearman_lines(d: dict[str, Any]) -> list[str]:
    """Spearman's rho of calib's draughts against the experiment's, with its interval."""
    rho = d.get("spearman_draught")
    if rho is None:
        return []
    ci = d.get("spearman_draught_ci90")
    band = f" (90 % interval from calib's own noise: {ci[0]:+.2f} to {ci[1]:+.2f})" if ci else ""
    out = [
        f"Spearman's rank correlation of calib's draughts with the experiment's, over the "
        f"{d['spearman_n']} elements run so far: {rho:+.2f}{band}; the goal is at least +0.6.",
    ]
    if d.get("spearman_paper_sim_vs_exp") is not None:
        out += [
            f"For scale: over the same elements the paper's own simulation (Table 3) ranks the "
            f"experiment at {d['spearman_paper_sim_vs_exp']:+.2f}, and at "
            f"{d['spearman_paper_sim_vs_exp_all']:+.2f} over all 14; calib's draughts rank the "
            f"paper's simulated ones at {d['spearman_vs_paper_sim']:+.2f}.",
        ]
    close, pairs = d.get("exp_neighbours_within_se", (None, None))
    if close is not None:
        out += [
            f"Of the {pairs} pairs of elements next to each other in the measured ranking, "
            f"{close} differ by less than their combined standard error: the ranking is a weak "
            "test of any simulation.",
        ]
    return out + [""]


def _sphere_mm(case: dict | None) -> float | None:
    """The sphere diameter (mm) of the case stored with a campaign; None if it does not say."""
    r = ((case or {}).get("particles") or {}).get("radius_m")
    return 2000 * r if isinstance(r, (int, float)) else None


def _sandbin_scale(case: dict | None) -> tuple[list[float] | None, float | None]:
    """The sand-bin campaign's steady window (m of travel) and sphere diameter (mm), from
    the case stored with it; None where the store does not say."""
    window = (((case or {}).get("measure")) or {}).get("window_m")
    return (list(window) if window else None), _sphere_mm(case)


def _table3_section(p: dict[str, Any], d: dict[str, Any]) -> list[str]:
    """Table 3: per element calib's draught and energy beside the experiment's and the
    paper's simulation; the ranking and the change from the original element."""
    rows, els = p["results_table3"]["rows"], d["elements"]
    window, d_mm = d["sandbin_window_m"], d["sandbin_sphere_diameter_mm"]
    paper_window = p["sand_bin_virtual"]["steady_window_m"]
    parts = []
    if window and [float(x) for x in window] != [float(x) for x in paper_window]:
        parts.append("over {:g}-{:g} m of travel in its shorter bin".format(*window))
    if d_mm is not None:
        parts.append(f"with {d_mm:g} mm spheres (the paper's: 5 mm)")
    out = [
        "## Table 3: draught and energy over {:g}-{:g} m of travel".format(*paper_window),
        "",
        *([f"calib measures {', '.join(parts)}.", ""] if parts else []),
        f"calib: {d['sandbin_runs_note']}."
        + side_walls_note(d.get("side_walls"))
        + depth_from_note(d.get("sandbin_depth_from"))
        + (
            f" The sand bin did not run at the angle's calibration: {d['sandbin_not_at_calibration']}."
            if d.get("sandbin_not_at_calibration")
            else ""
        ),
        "",
        "| element | exp F (N) | paper sim F | calib F | calib vs exp | paper vs exp | exp E (J) | calib E (J) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    ours: dict[str, float] = {}
    for el, sf, _sse, ef, _ese, _senergy, eenergy, _area in rows:
        e = els[el]
        f = math.nan if e["sim_draught_N"] is None else e["sim_draught_N"]
        ours[el] = f
        out.append(
            f"| {el} | {ef} | {sf} | {_msn(e['sim_draught_N'], e['sim_draught_sd_N'], e['sim_n'])} | "
            f"{_pct(f, ef)} | {_pct(sf, ef)} | {eenergy} | "
            f"{_msn(e['sim_energy_J'], e['sim_energy_sd_J'], e['sim_energy_n'])} |"
        )
    exp = {r[0]: r[3] for r in rows}
    sim = {r[0]: r[1] for r in rows}

    def rank(v: dict[str, float]) -> str:
        finite = {k: x for k, x in v.items() if math.isfinite(x)}
        return " < ".join(k for k, _ in sorted(finite.items(), key=lambda kv: kv[1]))

    def change(v: dict[str, float]) -> str:
        return ", ".join(f"{k} {_pct(v[k], v['Org'])}" for k in ("N2", "N5", "N1", "N3", "D3"))

    return out + [
        "",
        "Ranking, least draught first:",
        "",
        f"- experiment: {rank(exp)}",
        f"- paper simulation: {rank(sim)}",
        f"- calib: {rank(ours)}",
        "",
        "Change from the original element (relative to Org's draught):",
        "",
        f"- experiment: {change(exp)}",
        f"- paper simulation: {change(sim)}",
        f"- calib: {change(ours)}",
        "",
        f"The paper states these experiment differences relative to each element's own draught "
        f'instead: "{_finding(p, "experiment:")}".',
        "",
        f"In Table 3 the paper's simulation sits {_span(sim, exp)} above experiment (its text: "
        f'"{_finding(p, "simulation above")}"); its authors blame the printed tool surface. '
        + SCALE_NOTE
        + _resolution_note(d_mm)
        + _same_mesh_note(p),
        "",
    ]


def _same_mesh_note(p: dict[str, Any]) -> str:
    """Elements that calib builds as one mesh: the same family and Table 1 sizes, and
    the same Table 3 frontal area (O1 and O2, whose small edges calib does not model)."""
    area = {r[0]: r[7] for r in p["results_table3"]["rows"]}
    shapes: dict[tuple, list[str]] = {}
    for el, *shape in p["elements_table1"]["rows"]:
        shapes.setdefault((*shape, area[el]), []).append(el)
    twins = [names for names in shapes.values() if len(names) > 1]
    if not twins:
        return ""
    said = "; ".join(" and ".join(n) for n in twins)
    return (
        f" {said} share family, sizes and frontal area, so calib builds them as one mesh (the paper's "
        "small edges are not modelled): on one bed and seed their passes are one simulation, which the "
        "campaign runs once and gives to both."
    )


def _finding(p: dict[str, Any], start: str) -> str:
    """The paper's Table 3 finding (as transcribed in paper.yaml) that begins with ``start``."""
    return next(f for f in p["results_table3"]["findings"] if f.startswith(start))


def _span(a: dict[str, float], b: dict[str, float]) -> str:
    """The range of a over b over the elements, in %: '+0.9 to +13.7 %'."""
    pct = [100 * (a[k] - b[k]) / b[k] for k in a]
    return f"{min(pct):+.1f} to {max(pct):+.1f} %"


def _resolution_note(d_mm: float | None) -> str:
    """How many spheres span the 26-35 mm elements, and what that means for their ranking."""
    if d_mm is None:
        return ""
    return (
        f" With {d_mm:g} mm spheres the 26-35 mm elements are {26 / d_mm:.0f} to {35 / d_mm:.0f} "
        "particles wide, so shape differences between elements are at the edge of what this "
        "scale resolves."
    )


def katinas2025_data(aor: Path, sandbin: Path | None = None, aor_check: Path | None = None) -> dict[str, Any]:
    """The comparison's numbers (comparison.json), from the stores alone: the calibrated
    angle (deg, mean and sd over its runs, and over the fresh pours of ``aor_check`` at
    the same point: ``aor_n_check`` of ``aor_n``) at the lift speed (m/s) and sphere size
    (mm) it ran at, every verification point so far (:func:`verifications`), and per element the
    draught (N, mean, sd and standard error) and energy (J) beside the experiment's, with
    Spearman's rank correlation of the draughts over the elements run. ``elements`` is
    empty when the sand bin has no store."""
    p = paper("katinas2025")
    a = p["angle_of_repose"]
    st = _store(aor)
    best, v = _calibrated_angles(st)
    checked, why, check_min = [], None, 0.0
    if aor_check is not None and (Path(aor_check) / STORE_FILE).is_file() and best:
        checked, why, check_min = _check_angles(aor_check, best)
    v = v + checked
    case = st.get_meta("case") or {}
    d: dict[str, Any] = {
        "aor_deg": _finite(_mean(v)) if v else None,
        "aor_sd_deg": _sd(v),
        "aor_n": len(v),
        "aor_n_check": len(checked),
        "aor_check_note": why,
        "aor_check_wall_min": check_min,
        **{f"aor_{k}": v for k, v in declaration_flags(st).items()},
        "aor_point": best,
        "aor_at_bounds": at_bounds(best, searched_ranges(st)),
        "aor_runs_note": _runs_note(st),
        "aor_lift_speed_m_s": (case.get("cylinder") or {}).get("lift_speed_m_s"),
        "aor_sphere_diameter_mm": _sphere_mm(case),
        "aor_measured_deg": a["measured_deg"],
        "aor_paper_sim_deg": a["simulated_deg"],
        "aor_verifications": verifications(st, "angle_deg"),
        "elements": {},
        "spearman_draught": None,
    }
    if sandbin is not None and (Path(sandbin) / STORE_FILE).is_file():
        sb = _store(sandbin)
        d.update(_elements_data(p, sb))
        # the elements stand on the angle's calibration only if they ran at its point
        d["sandbin_not_at_calibration"] = _not_at(sb.get_meta("case") or {}, best) if best else None
    d["goals"] = [
        g.as_json() for g in katinas2025_goals(d, a["lift_speed_m_s"], len(p["results_table3"]["rows"]))
    ]
    return d


def _elements_data(p: dict[str, Any], sb: Store) -> dict[str, Any]:
    """Table 3 from the sand bin's store: per element calib's draught and energy beside the
    experiment's, and Spearman's rho of the draughts once three or more have run."""
    d: dict[str, Any] = {"elements": {}, "spearman_draught": None}
    recs = sb.records()
    d["sandbin_window_m"], d["sandbin_sphere_diameter_mm"] = _sandbin_scale(sb.get_meta("case"))
    d["sandbin_runs_note"], d["side_walls"] = _runs_note(sb), side_walls(recs)
    d["sandbin_depth_from"] = depth_from(sb.get_meta("case"))
    draughts: dict[str, list[float]] = {}  # N per seed, for the flow's seed scatter
    for el, sf, _sse, ef, _ese, _senergy, eenergy, _area in p["results_table3"]["rows"]:
        f, e = _at(recs, None, el, "draught_N"), _at(recs, None, el, "energy_J")
        draughts[el] = f
        se = _at(recs, None, el, "draught_se_N")
        d["elements"][el] = {
            "sim_draught_N": _finite(_mean(f)),
            "sim_draught_sd_N": _sd(f),
            "sim_draught_se_N": _se_of_mean(se) if len(se) == len(f) else None,
            "sim_n": len(f),
            "exp_draught_N": ef,
            "paper_sim_draught_N": sf,
            "sim_energy_J": _finite(_mean(e)),
            "sim_energy_sd_J": _sd(e),
            "sim_energy_n": len(e),
            "exp_energy_J": eenergy,
        }
    d["seed_scatter"] = {"draught_N": seed_scatter(draughts)}
    ran = [x for x in d["elements"].values() if x["sim_draught_N"]]
    if len(ran) >= 3:
        from scipy.stats import spearmanr

        sim, exp = [x["sim_draught_N"] for x in ran], [x["exp_draught_N"] for x in ran]
        d["spearman_draught"] = float(spearmanr(sim, exp).statistic)
        d["spearman_n"] = len(ran)
        d["spearman_draught_ci90"] = _spearman_ci90(sim, [x["sim_draught_se_N"] for x in ran], exp)
        # the goal's yardsticks over the same elements: how well the paper's own simulation
        # ranks the experiment, and how well calib ranks the paper's simulation
        rocky = [x["paper_sim_draught_N"] for x in ran]
        d["spearman_paper_sim_vs_exp"] = float(spearmanr(rocky, exp).statistic)
        d["spearman_vs_paper_sim"] = float(spearmanr(sim, rocky).statistic)
        every = p["results_table3"]["rows"]
        d["spearman_paper_sim_vs_exp_all"] = float(
            spearmanr([r[1] for r in every], [r[3] for r in every]).statistic
        )
        d["exp_neighbours_within_se"] = _neighbours_within_se(every)
    return d


def _neighbours_within_se(rows: list[list[Any]]) -> tuple[int, int]:
    """(how many, of how many) pairs of elements adjacent in the measured draught ranking
    differ by less than sqrt(se_a² + se_b²), their combined standard error (Table 3 rows:
    element, sim N, sim se N, exp N, exp se N, ...)."""
    ranked = sorted(rows, key=lambda r: r[3])
    close = sum(1 for a, b in itertools.pairwise(ranked) if b[3] - a[3] < math.hypot(a[4], b[4]))
    return close, len(ranked) - 1


def _spearman_ci90(
    sim: list[float], se: list[float | None], exp: list[float], draws: int = 2000
) -> list[float] | None:
    """A 90 % interval of Spearman's rho between calib's and the experiment's draughts,
    from calib's noise alone: each element's draught drawn from a normal with its standard
    error, ``draws`` times (fixed seed); None when an element has no standard error."""
    if any(s is None for s in se):
        return None
    from scipy.stats import rankdata

    rng = np.random.default_rng(0)
    x = rng.normal(np.asarray(sim), np.asarray(se, dtype=float), size=(draws, len(sim)))
    rx = rankdata(x, axis=1)
    ry = rankdata(exp)
    rx, ry = rx - rx.mean(axis=1, keepdims=True), ry - ry.mean()
    rho = (rx @ ry) / np.sqrt((rx * rx).sum(axis=1) * (ry @ ry))
    lo, hi = np.percentile(rho, [5, 95])
    return [float(lo), float(hi)]


def katinas2025_plot(aor: Path, path: Path) -> Path | None:
    """The piles at the calibrated point (PNG): each pour's surface h(r) and fitted flank,
    with the measured angle's slope drawn through the flanks' mean midpoint; None if the
    store has no calibrated point with profiles."""
    st = _store(aor)
    best = _best(st)
    recs = [
        r
        for r in st.records()
        if best and r.ok and same_point(r.params, best) and r.measures.get("pile_profile_r_m")
    ]
    if not recs:
        return None
    plt = pyplot()

    a = paper("katinas2025")["angle_of_repose"]
    fig, ax = plt.subplots(figsize=(6, 3.4))
    mids = []
    for k, r in enumerate(recs):
        rr, hh = np.asarray(r.measures["pile_profile_r_m"]), np.asarray(r.measures["pile_profile_h_m"])
        ax.plot(1e3 * rr, 1e3 * hh, "-", color=f"C{k % 10}", lw=0.8, alpha=0.7)
        a0, b = r.measures["pile_flank_m"]
        mid = 0.5 * (rr.min() + rr.max())
        mids.append((mid, a0 + b * mid))
    rm, hm = np.mean(mids, axis=0)
    slope = -math.tan(math.radians(a["measured_deg"]))
    xs = np.array([0.5 * rm, 1.5 * rm])
    ax.plot(1e3 * xs, 1e3 * (hm + slope * (xs - rm)), "k--", label=f"measured {a['measured_deg']}°")
    ang = [r.measures["angle_deg"] for r in recs]
    ax.set_title(
        f"{len(recs)} pours at the calibrated point: {np.mean(ang):.2f} ± {np.std(ang, ddof=1) if len(ang) > 1 else 0:.2f}°"
    )
    ax.set_xlabel("radius (mm)")
    ax.set_ylabel("pile height (mm)")
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def katinas2025_table3_plot(d: dict[str, Any], path: Path) -> Path | None:
    """Table 3 (PNG): per element the experiment's draught, the paper's simulation and
    calib's (from :func:`katinas2025_data`'s ``elements``); None if no element ran."""
    els = d.get("elements") or {}
    if not any(e["sim_draught_N"] is not None for e in els.values()):
        return None
    plt = pyplot()

    x = np.arange(len(els))
    fig, ax = plt.subplots(figsize=(8, 3.6))
    paper_window = "{:g}-{:g} m".format(*paper("katinas2025")["sand_bin_virtual"]["steady_window_m"])
    window = "{:g}-{:g} m".format(*d["sandbin_window_m"]) if d.get("sandbin_window_m") else paper_window
    ax.plot(x, column(els, "exp_draught_N"), "ko", label=f"experiment ({paper_window})")
    ax.plot(x, column(els, "paper_sim_draught_N"), "^", color="C0", label=f"paper, Rocky ({paper_window})")
    ax.plot(x, column(els, "sim_draught_N"), "s", color="C3", label=f"calib, LIGGGHTS reduced ({window})")
    ax.set_xticks(x, list(els))
    ax.set_xlabel("element")
    ax.set_ylabel("draught over each steady window (N)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8, loc="lower right")
    return save_figure(fig, path)
