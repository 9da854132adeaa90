"""ucgul2020 beside calib: the test-11 calibration, tests 1-11, the furrow areas and the
speed and depth trends of the draught."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from calib.papers.common import (
    SCALE_NOTE,
    _at_chosen,
    _best,
    _bin,
    _bin_note,
    _finite,
    _mean,
    _msn,
    _p,
    _pt,
    _runs_note,
    _sd,
    _search_rows,
    _store,
    _v,
    chosen_point_text,
    column,
    declaration_flags,
    depth_from,
    depth_from_note,
    paper,
    pyplot,
    repeats_at_points,
    save_figure,
    seed_scatter,
    side_walls,
    side_walls_note,
)
from calib.papers.goals import goals_markdown, ucgul2020_goals
from calib.papers.provenance import at_bounds, at_bounds_text, searched_ranges
from calib.space import same_point
from calib.store import STORE_FILE


def ucgul2020(campaign: Path, body_test: Path | None = None) -> str:
    """ucgul2020: calibration on test 11, predictions of tests 1-11, furrow areas, trends
    (and the mouldboard body test, given its campaign folder)."""
    return ucgul2020_markdown(ucgul2020_data(campaign, body_test))


def ucgul2020_markdown(d: dict[str, Any]) -> str:
    """The comparison's Markdown from :func:`ucgul2020_data`'s numbers."""
    p = paper("ucgul2020")
    m11 = p["calibration_table3"]["derived_measured_test11_kN"]
    return "\n".join(
        [
            "# ucgul2020 beside calib",
            "",
            *_calibration_section(p, d),
            *_tests_section(p, d),
            "",
            "Trends of the draught:",
            "",
            *_trend_lines(p, d),
            *_body_section(p, d.get("body_test")),
            "",
            f"Test 11's measured draught (~{m11['draught']:.2f} kN) and vertical force (~{m11['vertical_down']:.2f} kN "
            "down) are derived from "
            "Table 4; no other test's measured forces are printed, so the others are compared by their trends. "
            + SCALE_NOTE
            + _bin_note(d["bin"])
            + side_walls_note(d.get("side_walls")),
            "",
            *goals_markdown(d["goals"]),
        ]
    )


def _calibration_section(p: dict[str, Any], d: dict[str, Any]) -> list[str]:
    """Table 3: the paper's trial-and-error runs beside calib's test-11 runs."""
    cal_rows = p["calibration_table3"]["rows"]
    chosen = min(cal_rows, key=lambda r: r[5])  # the paper's choice: the smallest error
    out = [
        "## Calibration on test 11",
        "",
        f"The paper (Table 3): {len(cal_rows)} trial-and-error runs; restitution {chosen[0]}, yield strength "
        f"{float(chosen[1]) / 1e6:g} MPa; total force {chosen[4]} kN against the measured "
        f"{p['calibration_table3']['measured_total_kN']} kN. calib: {d['runs_note']}; "
        f"{chosen_point_text(d['point'], d['declared'], d.get('verified', True))}."
        f"{at_bounds_text(d.get('at_bounds') or [])}",
        "",
        "Test 11 runs of the search beside the paper's trial-and-error runs (Table 3):",
        "",
        "| source | restitution | yield strength (MPa) | rolling friction | draught (kN) | vertical (kN, + up) |",
        "|---|---|---|---|---|---|",
    ]
    for e, y, dr_kn, vt_kn, _tot, _err in cal_rows:
        out.append(f"| paper | {e} | {float(y) / 1e6:g} | not stated | {dr_kn} | -{vt_kn} |")
    for r in d["search"]:
        soil = _soil(r["params"], d.get("soil") or {})
        y_mpa = {"Y": soil["Y"] / 1e6} if isinstance(soil["Y"], float) else {}
        dr, vt = r["draught_N"], r["vertical_N"]
        out.append(
            f"| calib ({r['phase']}) | {_p(soil, 'e')} | {_p(y_mpa, 'Y')} | {_p(soil, 'mu_r')} | "
            f"{_v(None if dr is None else dr / 1e3, '.2f')} | {_v(None if vt is None else vt / 1e3, '+.2f')} |"
        )
    return out


def _soil(params: dict[str, Any], case_soil: dict[str, Any]) -> dict[str, Any]:
    """A run's restitution ``e``, yield strength ``Y`` (Pa) and rolling friction ``mu_r``:
    its searched values, else the campaign case's (``case_soil``, :func:`_case_soil`)."""
    rolling = params.get("rolling_resistance", params.get("mu_r"))
    return {
        "e": params.get("e", case_soil.get("e")),
        "Y": params.get("Y", case_soil.get("Y")),
        "mu_r": rolling if rolling is not None else case_soil.get("mu_r"),
    }


def _case_soil(case: dict[str, Any] | None) -> dict[str, Any]:
    """The soil values of a campaign's stored case that its search may leave unsearched."""
    case = case or {}
    ss = case.get("sand_sand") or {}
    return {
        "e": ss.get("restitution"),
        "Y": (case.get("contact") or {}).get("yield_strength_Pa"),
        "mu_r": ss.get("rolling_friction"),
    }


def _body_section(p: dict[str, Any], body: dict[str, Any] | None) -> list[str]:
    """The body test: test 11 with each mouldboard body, against the measured forces."""
    if not body:
        return []
    m11 = p["calibration_table3"]["derived_measured_test11_kN"]
    f11 = next(r[1] for r in p["furrow_table5"]["rows"] if r[0] == 11)
    out = [
        "",
        "## The mouldboard body (test 11)",
        "",
        "Each condition of `cases/ucgul2020/doe_body.yaml` is a body shape, run on one bed at "
        f"restitution {_v(body['restitution'], 'g')} and yield strength "
        f"{_v(body['yield_strength_MPa'], 'g')} MPa; ± is each pass's batch-means standard error. "
        f"Measured: {1e3 * m11['draught']:.0f} N, {-1e3 * m11['vertical_down']:+.0f} N, {f11:,} mm²."
        + depth_from_note(body.get("depth_from")),
        "",
        "| body (condition) | draught (N) | vertical (N, + up) | furrow (mm²) |",
        "|---|---|---|---|",
    ]
    for r in body["runs"]:
        out.append(
            f"| {r['condition']} | {_v(r['draught_N'], '.0f')} ± {_v(r['draught_se_N'], '.0f')} | "
            f"{_v(r['vertical_N'], '+.0f')} ± {_v(r['vertical_se_N'], '.0f')} | {_v(r['furrow_area_mm2'], ',.0f')} |"
        )
    return out


def _body_data(folder: Path) -> dict[str, Any]:
    """The body test's soil (restitution, yield strength in MPa) and its completed runs in
    the store's order: condition, forces (N) and furrow area (mm²)."""
    st = _store(folder)
    case = st.get_meta("case") or {}
    keys = ("draught_N", "draught_se_N", "vertical_N", "vertical_se_N", "furrow_area_mm2")
    y = (case.get("contact") or {}).get("yield_strength_Pa")
    return {
        "depth_from": depth_from(case),
        "restitution": (case.get("sand_sand") or {}).get("restitution"),
        "yield_strength_MPa": y / 1e6 if isinstance(y, (int, float)) else None,
        "runs": [
            {"condition": r.condition, **{k: _finite(float(r.measures.get(k, float("nan")))) for k in keys}}
            for r in st.records()
            if r.ok
        ],
    }


def _tests_section(p: dict[str, Any], d: dict[str, Any]) -> list[str]:
    """Tests 1-11 at the calibrated point with the furrow areas."""
    out = [
        "",
        "## Tests 1-11 (Table 1), furrow areas (Table 5)",
        "",
        "| test | width (mm) | depth (m) | speed (m/s) | calib draught (N) | calib vertical (N) | "
        "furrow measured (mm²) | paper DEM error | calib furrow (mm²) | calib error |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t, w, dep, v in p["tests_table1"]["rows"]:
        x = d["tests"][str(t)]
        out.append(
            f"| {t} | {w} | {dep} | {v} | {_msn(x['sim_draught_N'], x['sim_draught_sd_N'], x['sim_n'])} | "
            f"{_msn(x['sim_vertical_N'], x['sim_vertical_sd_N'], x['sim_vertical_n'])} | "
            f"{x['measured_furrow_mm2']} | {x['paper_dem_furrow_error_pct']} % | "
            f"{_msn(x['sim_furrow_mm2'], x['sim_furrow_sd_mm2'], x['sim_furrow_n'])} | "
            f"{_v(x['sim_furrow_error_pct'], '.1f', ' %')} |"
        )
    if d["point"] is None:
        out += [
            "",
            "No point has been chosen yet (the campaign has not finished its search), so no test "
            "is shown at one; the search's test-11 runs are listed above.",
        ]
    return out


def _trend_lines(p: dict[str, Any], d: dict[str, Any]) -> list[str]:
    """The speed and depth trends of the draught, measured against calib's."""
    speeds, depths, _sp, _dp = _trend_pairs(p)
    mt = p["errors_table4"]["measured_trends_pct"]

    def one(x: float | None, se: float | None) -> str:
        return "n/a" if x is None else f"{x:+.1f}" + ("" if se is None else f" ± {se:.1f}") + " %"

    def sim(key: str) -> str:
        t = d[key]
        se = t.get("sim_se") or [None] * len(t["sim"])
        text = ", ".join(one(x, e) for x, e in zip(t["sim"], se, strict=True))
        return text + (
            " (± a standard error from the seed scatter)" if any(e is not None for e in se) else ""
        )

    return [
        f"- speed {speeds[0]:g} → {speeds[-1]:g} m/s (depth {', '.join(f'{x:g}' for x in depths)} m): measured "
        f"+{mt['speed'][0]} to +{mt['speed'][1]} %; calib {sim('speed_trend_pct')}.",
        f"- depth {depths[0]:g} → {depths[-1]:g} m (speed {', '.join(f'{x:g}' for x in speeds)} m/s): measured "
        f"+{mt['depth'][0]} to +{mt['depth'][1]} %; calib {sim('depth_trend_pct')}.",
    ]


def _trend_pairs(
    p: dict[str, Any],
) -> tuple[list[float], list[float], list[tuple[int, int]], list[tuple[int, int]]]:
    """The full-width body's speeds and depths, and the test pairs of each trend:
    (slowest, fastest) at every depth and (shallowest, deepest) at every speed."""
    tests = p["tests_table1"]["rows"]
    full = [r for r in tests if r[1] == max(x[1] for x in tests)]
    speeds, depths = sorted({r[3] for r in full}), sorted({r[2] for r in full})
    by = {(r[2], r[3]): r[0] for r in full}
    sp = [(by[(d, speeds[0])], by[(d, speeds[-1])]) for d in depths]
    dp = [(by[(depths[0], v)], by[(depths[-1], v)]) for v in speeds]
    return speeds, depths, sp, dp


MEASURES = ("draught_N", "vertical_N", "furrow_area_mm2")  # per test, at the chosen point


def ucgul2020_data(campaign: Path, body_test: Path | None = None) -> dict[str, Any]:
    """The comparison's numbers (comparison.json), from the store alone: the chosen point
    (None while the search runs), the search's test-11 runs, per test the draught and
    vertical force (N, + up) and furrow area (mm²) at that point (mean, sd, n) beside the
    measured ones (the measured draught is known for test 11 only), and the speed and
    depth trends of the draught (%); ``body_test`` (a campaign folder, optional) adds
    ``body_test``, its runs' forces (N) and furrow areas (mm²) per body."""
    p = paper("ucgul2020")
    st = _store(campaign)
    recs, best = st.records(), _best(st)
    m11 = p["calibration_table3"]["derived_measured_test11_kN"]
    furrow = {r[0]: (r[1], r[3]) for r in p["furrow_table5"]["rows"]}
    tests: dict[str, Any] = {}
    draught: dict[int, float] = {}
    for t, *_ in p["tests_table1"]["rows"]:
        dr, vt, fa = (_at_chosen(recs, best, f"test{t}", m) for m in MEASURES)
        draught[t] = _mean(dr)
        meas, dem_err = furrow.get(t, (None, None))
        tests[str(t)] = {
            "sim_draught_N": _finite(_mean(dr)),
            "sim_draught_sd_N": _sd(dr),
            "sim_n": len(dr),
            "sim_vertical_N": _finite(_mean(vt)),
            "sim_vertical_sd_N": _sd(vt),
            "sim_vertical_n": len(vt),
            "measured_draught_N": 1e3 * m11["draught"] if t == 11 else None,
            "sim_furrow_mm2": _finite(_mean(fa)),
            "sim_furrow_sd_mm2": _sd(fa),
            "sim_furrow_n": len(fa),
            "measured_furrow_mm2": meas,
            "paper_dem_furrow_error_pct": dem_err,
            "sim_furrow_error_pct": _finite(abs(_mean(fa) - meas) / meas * 100) if fa and meas else None,
        }
    _speeds, _depths, sp, dp = _trend_pairs(p)
    mt = p["errors_table4"]["measured_trends_pct"]

    # the seed scatter of every point run at several seeds: the chosen point's tests, and
    # test 11's verification points (the chosen point may be a one-seed search run)
    elsewhere = [r for r in recs if best is None or not same_point(r.params, best)]
    scatter = {
        m: seed_scatter(
            {f"test{t}": _at_chosen(recs, best, f"test{t}", m) for t, *_ in p["tests_table1"]["rows"]}
            | repeats_at_points(elsewhere, "test11", m, "test11")
        )
        for m in ("draught_N", "furrow_area_mm2")
    }

    def pct(pairs: list[tuple[int, int]]) -> list[float | None]:
        return [_finite(100 * (draught[b] - draught[a]) / draught[a]) for a, b in pairs]

    def pct_se(pairs: list[tuple[int, int]]) -> list[float | None]:
        # 100 b/a: its relative standard error is the two means' in quadrature (delta method)
        cv = (scatter["draught_N"] or {}).get("cv")
        n = {t: tests[str(t)]["sim_n"] for t in draught}
        return [
            _finite(100 * draught[b] / draught[a] * cv * math.sqrt(1 / n[a] + 1 / n[b]))
            if cv is not None and n[a] and n[b]
            else None
            for a, b in pairs
        ]

    d = {
        "point": best,
        "at_bounds": at_bounds(best, searched_ranges(st)),
        **declaration_flags(st),
        "runs_note": _runs_note(st),
        "bin": _bin(st.get_meta("case")),
        "side_walls": side_walls(recs),
        "soil": _case_soil(st.get_meta("case")),
        # by restitution, then yield strength, then rolling friction (the searched of them)
        "search": sorted(
            _search_rows(recs, "test11", ("draught_N", "vertical_N")),
            key=lambda r: tuple(r["params"].get(k, 0) for k in ("e", "Y", "rolling_resistance", "mu_r")),
        ),
        "tests": tests,
        "seed_scatter": scatter,
        # measured: the paper's range over the pairs (Table 4 prints no per-pair trend)
        "speed_trend_pct": {"sim": pct(sp), "sim_se": pct_se(sp), "measured": mt["speed"], "pairs": sp},
        "depth_trend_pct": {"sim": pct(dp), "sim_se": pct_se(dp), "measured": mt["depth"], "pairs": dp},
    }
    if body_test is not None and (Path(body_test) / STORE_FILE).is_file():
        d["body_test"] = _body_data(body_test)
    d["goals"] = [g.as_json() for g in ucgul2020_goals(d)]
    return d


def ucgul2020_plot(d: dict[str, Any], path: Path) -> Path | None:
    """Tables 1 and 5 (PNG): per test calib's draught (with the measured one of test 11)
    and the furrow areas beside the measured ones, from :func:`ucgul2020_data`; None if
    no test ran."""
    tests = d.get("tests") or {}
    if not any(t["sim_draught_N"] is not None for t in tests.values()):
        return None
    plt = pyplot()

    x = np.arange(len(tests))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    a1.plot(x, column(tests, "measured_draught_N", 1e-3), "ko", label="measured (test 11)")
    a1.plot(x, column(tests, "sim_draught_N", 1e-3), "s", color="C3", label="calib")
    a1.set_ylabel("draught (kN)")
    a2.plot(x, column(tests, "measured_furrow_mm2", 1e-3), "ko", label="measured (Table 5)")
    a2.plot(x, column(tests, "sim_furrow_mm2", 1e-3), "s", color="C3", label="calib")
    a2.set_ylabel("furrow area (10³ mm²)")
    for ax in (a1, a2):
        ax.set_xticks(x, list(tests))
        ax.set_xlabel("test")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=8)
    return save_figure(fig, path)


def _furrow_runs(recs: list[Any], best: dict[str, Any] | None, test: int) -> list[Any]:
    """The completed runs of ``test`` among ``recs`` (a store's records) that kept their
    furrow profile: at the chosen point, or every one while no point is chosen."""
    return [
        r
        for r in recs
        if r.ok and r.condition == f"test{test}" and "furrow_y_m" in r.measures
        and (best is None or same_point(r.params, best))
    ]  # fmt: skip


def _furrow_panel(ax: Any, recs: list[Any], best: dict[str, Any] | None) -> None:
    """One test's profiles on ``ax``: the surface before (dotted) and after (solid) the
    pass, in mm, a colour per run, each labelled with its area."""
    for k, r in enumerate(recs):
        m = r.measures
        y = 1e3 * np.asarray(m["furrow_y_m"], dtype=float)
        c = f"C{k % 10}"
        ax.plot(y, 1e3 * np.asarray(m["furrow_z_before_m"], dtype=float), ":", color=c, lw=0.8)
        # with no point chosen yet the runs are the search's points, not seeds of one
        who = f"seed {r.replicate}" if best else _pt(r.params)
        ax.plot(y, 1e3 * np.asarray(m["furrow_z_m"], dtype=float), "-", color=c, lw=1.2,
                label=f"{who}: {m['furrow_area_mm2']:.0f} mm²")  # fmt: skip
    ax.legend(fontsize=7)


def _measured_furrows() -> dict[int, float]:
    """Table 5's measured furrow area per test, mm²."""
    return {r[0]: r[1] for r in paper("ucgul2020")["furrow_table5"]["rows"]}


def ucgul2020_furrow_plot(campaign: Path, path: Path, test: int = 11) -> Path | None:
    """The furrow of ``test`` at the calibrated point (PNG): the surface across y before and
    after the pass, per seed, with the measured area beside the simulated one; while no
    point is chosen, every run of the search, each labelled with its point. None if no
    such run kept its profile."""
    st = _store(campaign)
    best = _best(st)
    recs = _furrow_runs(st.records(), best, test)
    if not recs:
        return None
    plt = pyplot()
    measured = _measured_furrows().get(test)
    fig, ax = plt.subplots(figsize=(7, 3.4))
    _furrow_panel(ax, recs, best)
    title = f"test {test}: furrow after the pass (solid) against the bed before it (dotted)"
    if measured is not None:
        title += f"; measured {measured:.0f} mm²"
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("across the travel, y (mm)")
    ax.set_ylabel("surface height (mm)")
    return save_figure(fig, path)


def ucgul2020_furrows_plot(campaign: Path, path: Path) -> Path | None:
    """Every test's furrow at the chosen point (PNG), a panel per test that has run, its
    body width, depth and speed and the measured area in its title: where the simulated
    furrow and the measured one part (a shallow slice that does not fall back) shows in
    the profiles, not in the areas alone. None before a point is chosen or run."""
    st = _store(campaign)
    best = _best(st)
    if best is None:
        return None
    rows = {r[0]: r for r in paper("ucgul2020")["tests_table1"]["rows"]}
    every = st.records()
    runs = {t: recs for t in sorted(rows) if (recs := _furrow_runs(every, best, t))}
    if not runs:
        return None
    plt = pyplot()
    measured = _measured_furrows()
    cols = min(3, len(runs))
    nrows = -(-len(runs) // cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 2.9 * nrows), squeeze=False, sharey=True)
    for ax, (t, recs) in zip(axes.flat, runs.items(), strict=False):  # spare panels stay empty
        _furrow_panel(ax, recs, best)
        _, width_mm, depth_m, speed = rows[t][:4]
        title = f"test {t}: {width_mm:g} mm, {1e3 * depth_m:g} mm deep, {speed:g} m/s"
        if t in measured:
            title += f"\nmeasured {measured[t]:.0f} mm²"
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("y (mm)", fontsize=8)
    for ax in axes.flat[len(runs) :]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("surface (mm)", fontsize=8)
    fig.suptitle(
        "furrows at the chosen point: after the pass (solid), the bed before it (dotted)", fontsize=9
    )
    return save_figure(fig, path)
