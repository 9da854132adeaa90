"""Side-by-side comparisons of this project's campaigns with the three papers' tables.

Each function reads finished campaign folders (their stores) and the paper's transcribed
tables (``cases/<paper>/paper.yaml``) and returns Markdown: the paper's numbers beside
ours, table by table, with the differences stated in plain words.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from calib.resources import cases_dir
from calib.space import same_point
from calib.stats import compare
from calib.store import RunRecord, Store


def paper(name: str) -> dict[str, Any]:
    return yaml.safe_load((cases_dir() / name / "paper.yaml").read_text())


def _store(folder: Path) -> Store:
    db = Path(folder) / "campaign.sqlite"
    if not db.is_file():
        raise FileNotFoundError(f"{db}: no campaign here (run its make target first)")
    return Store(db)


def _best(store: Store) -> dict[str, Any] | None:
    d = store.get_meta("declared")
    return d["point"] if d else store.get_meta("best_point")


def _at(recs: list[RunRecord], point: dict | None, condition: str, measure: str) -> list[float]:
    return [
        float(r.measures[measure])
        for r in recs
        if r.ok
        and r.condition == condition
        and measure in r.measures
        and (point is None or same_point(r.params, point))
    ]


def _ms(v: list[float]) -> str:
    if not v:
        return "n/a"
    m = np.mean(v)
    return f"{m:.1f} ± {np.std(v, ddof=1):.1f} (n={len(v)})" if len(v) > 1 else f"{m:.1f} (n=1)"


def _pct(a: float, b: float) -> str:
    return "n/a" if not (math.isfinite(a) and math.isfinite(b)) or b == 0 else f"{100 * (a - b) / b:+.1f} %"


def _p(point: dict | None, name: str) -> str:
    v = (point or {}).get(name)
    return f"{v:.3g}" if isinstance(v, float) else "n/a" if v is None else str(v)


def _pt(point: dict | None) -> str:
    return ", ".join(f"{k} {_p(point, k)}" for k in (point or {})) or "n/a"


def _n(x: float, unit: str = "", fmt: str = ".1f") -> str:
    return format(x, fmt) + unit if math.isfinite(x) else "n/a"


def _mean(v: list[float]) -> float:
    return float(np.mean(v)) if v else math.nan


def _runs_note(store: Store) -> str:
    recs = store.records()
    d = store.get_meta("declared")
    wall = sum(r.wall_s or 0 for r in recs)
    if d:
        used = f"declared after {d['runs_used']} simulations"
    elif store.get_meta("state") == "running":
        used = "the campaign is unfinished (stopped or still running; it resumes from this store)"
    else:
        used = "not declared within the budget"
    return f"{len(recs)} simulations in the store, {used}; summed LIGGGHTS wall time {wall / 60:.1f} min"


SCALE_NOTE = (
    "Reduced scale (coarser spheres, a smaller bin, fewer particles across the tool) is the "
    "likely cause of differences in absolute force; trends and rankings are the fairer test."
)


def _finite(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def kure2021_data(calibration: Path, table3: Path | None = None) -> dict[str, Any]:
    """kure2021's numbers beside calib's, from the stores alone (JSON-ready; None = not run).

    Keys: ``table3`` {run: {paper_N, sim_N, sim_n, E_MPa, rolling, mu_tool}}, ``trends``
    (paper and calib % changes), ``wing0_sim_N``, ``wing0_verified_seeds``, ``calibrated``
    (the point), ``runs_note``, and ``wings`` {wing: {sim_mean_N, sim_sd_N, sim_n,
    measured_mean_N, measured_sd_N, paper_model_N, paper_p, welch_p, f_p}}."""
    p = paper("kure2021")
    out: dict[str, Any] = {"table3": None, "trends": None, "calibrated": None, "wings": None}
    if table3 is not None and (Path(table3) / "campaign.sqlite").is_file():
        recs = _store(table3).records()
        rows: dict[str, Any] = {}
        for run, E, rr, mus, _mud, f in p["doe_table3"]["rows"]:
            pt = {
                "E": float(f"{E * 1e6:.3g}"),
                "rolling_resistance": "off" if rr is None else rr,
                "mu_tool": mus,
            }
            v = [
                float(r.measures["draught_N"])
                for r in recs
                if r.ok and "draught_N" in r.measures and _same(r.params, pt)
            ]
            rows[str(run)] = {
                "E_MPa": E,
                "rolling": "off" if rr is None else rr,
                "mu_tool": mus,
                "paper_N": f,
                "sim_N": _finite(_mean(v)),
                "sim_n": len(v),
            }
        out["table3"] = rows

        def trend(a: str, b: str, key: str) -> float | None:
            x, y = rows[a][key], rows[b][key]
            return None if x is None or y is None or x == 0 else 100.0 * (y - x) / x

        out["trends"] = {
            name: {"paper_pct": trend(a, b, "paper_N"), "sim_pct": trend(a, b, "sim_N")}
            for name, a, b in (
                ("E 8 -> 2 MPa, rolling off (runs 1 -> 4)", "1", "4"),
                ("rolling off -> 0.15 at E 2 MPa (runs 4 -> 5)", "4", "5"),
                ("rolling 0.15 -> 0.20 (runs 5 -> 7)", "5", "7"),
            )
        }
    if not (Path(calibration) / "campaign.sqlite").is_file():
        if out["table3"] is None:
            _store(calibration)  # neither campaign exists: say which to run
        return out
    st = _store(calibration)
    recs = st.records()
    best = _best(st)
    w0 = _at(recs, best, "wing0", "draught_N")
    out.update(
        calibrated=best,
        runs_note=_runs_note(st),
        wing0_sim_N=_finite(_mean(w0)),
        wing0_verified_seeds=len(w0),
        wings={},
    )
    n_meas = p["validation_table4"]["assumed_n"]
    for wing, meas, msd, model, mosd, pp in p["validation_table4"]["rows"]:
        v = _at(recs, best, f"wing{wing}", "draught_N")
        c = compare(v, meas, msd, n_meas)
        out["wings"][str(wing)] = {
            "measured_n": n_meas,
            "sim_mean_N": _finite(c.sim_mean),
            "sim_sd_N": _finite(c.sim_sd),
            "sim_n": c.sim_n,
            "measured_mean_N": meas,
            "measured_sd_N": msd,
            "paper_model_N": model,
            "paper_model_sd_N": mosd,
            "paper_p": pp,
            "welch_p": _finite(c.welch_p),
            "f_p": _finite(c.f_p),
        }
    return out


def _v(x: float | None, fmt: str = ".1f", unit: str = "") -> str:
    return "n/a" if x is None else format(x, fmt) + unit


def kure2021(calibration: Path, table3: Path | None = None) -> str:
    """kure2021: Table 3 replay trends, the calibration, Table 4 validation (Markdown)."""
    return kure2021_markdown(kure2021_data(calibration, table3), calibration)


def kure2021_markdown(d: dict[str, Any], calibration: Path | str = "") -> str:
    p = paper("kure2021")
    rows3 = p["doe_table3"]["rows"]
    row_c = next(r for r in rows3 if r[0] == p["doe_table3"]["chosen_run"])
    w0_mean = p["validation_table4"]["rows"][0][1]
    out = ["# kure2021 beside calib", ""]
    if d["table3"] is not None:
        out += [
            "## Table 3 replayed (wing 0, 0.1 m deep, 0.1 m/s)",
            "",
            "| run | E (MPa) | rolling | mu_tool | paper force (N) | calib draught (N) | seeds |",
            "|---|---|---|---|---|---|---|",
        ]
        for run, r in d["table3"].items():
            out.append(
                f"| {run} | {r['E_MPa']} | {r['rolling']} | {r['mu_tool']} | {r['paper_N']} | "
                f"{_v(r['sim_N'])} | {r['sim_n']} |"
            )
        out.append("")
        for name, t in d["trends"].items():
            out.append(
                f"- {name}: paper {_v(t['paper_pct'], '+.1f', ' %')}, calib {_v(t['sim_pct'], '+.1f', ' %')}."
            )
        chosen = str(p["doe_table3"]["chosen_run"])
        rc = d["table3"][chosen]
        out += [
            f"- Run {chosen} (the paper's choice): paper {rc['paper_N']} N, calib {_v(rc['sim_N'], '.1f', ' N')} "
            f"against the measured {w0_mean} N.",
            "",
        ]
    if d["wings"] is None:
        return "\n".join(out + [f"The calibration on wing 0 has not been run ({calibration}).", ""])
    out += [
        "## Calibration on wing 0",
        "",
        f"The paper: {len(rows3)} manual runs, chosen run {row_c[0]} (E {row_c[1]} MPa, rolling "
        f"{row_c[2] if row_c[2] is not None else 'off'}, sand-tool {row_c[3]}). "
        f"calib: {d['runs_note']}; calibrated {_pt(d['calibrated'])}; wing 0 "
        f"{_v(d['wing0_sim_N'], '.1f', ' N')} over {d['wing0_verified_seeds']} seeds.",
        "",
        "## Table 4: validation on all wings",
        "",
        "| wing | measured (N) | paper model (N) | paper p | calib (N) | calib Welch p | calib F-test p |",
        "|---|---|---|---|---|---|---|",
    ]
    for wing, w in d["wings"].items():
        sim = "n/a" if w["sim_mean_N"] is None else f"{w['sim_mean_N']:.1f}"
        if w["sim_sd_N"] is not None:
            sim += f" ± {w['sim_sd_N']:.1f}"
        sim += f" (n={w['sim_n']})"
        out.append(
            f"| {wing} | {w['measured_mean_N']} ± {w['measured_sd_N']} | {w['paper_model_N']} ± "
            f"{w['paper_model_sd_N']} | {w['paper_p']} | {sim} | {_v(w['welch_p'], '.3g')} | {_v(w['f_p'], '.3g')} |"
        )
    n_assumed = p["validation_table4"]["assumed_n"]
    out += [
        "",
        f"Measured scatter n = {n_assumed} is assumed (the paper does not print it). " + SCALE_NOTE,
        "",
    ]
    return "\n".join(out)


def kure2021_plot(d: dict[str, Any], path: Path) -> Path | None:
    """Table 3: the paper's force and calib's draught per run (PNG), or None if not run."""
    if d["table3"] is None:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = list(d["table3"])
    x = np.arange(len(runs))
    paper_f = [d["table3"][r]["paper_N"] for r in runs]
    sim = [d["table3"][r]["sim_N"] if d["table3"][r]["sim_N"] is not None else np.nan for r in runs]
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(x, paper_f, "o", label="paper (Rocky)")
    ax.plot(x, sim, "s", label="calib (LIGGGHTS, reduced)")
    m, sd = paper("kure2021")["validation_table4"]["rows"][0][1:3]
    ax.axhspan(m - sd, m + sd, color="0.8", label=f"measured {m} ± {sd} N (wing 0)")
    ax.set_xticks(x, runs)
    ax.set_xlabel("Table 3 run")
    ax.set_ylabel("draught force (N)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _same(a: dict, b: dict) -> bool:
    for k, v in b.items():
        x = a.get(k)
        if isinstance(v, float) and isinstance(x, (int, float)):
            if not math.isclose(v, x, rel_tol=1e-6):
                return False
        elif str(x) != str(v):
            return False
    return True


def _lift_note(a: dict, best: dict | None, case: dict | None) -> str:
    """The paper's lift speed against the one this calibration ran at (from the store),
    and its friction plus rolling resistance against the paper's."""
    speed = ((case or {}).get("cylinder") or {}).get("lift_speed_m_s")
    text = f"The paper lifts at {a['lift_speed_m_s']} m/s"
    if isinstance(speed, (int, float)):
        same = abs(speed - a["lift_speed_m_s"]) <= 1e-9
        text += f"; this calibration lifted at {speed:g} m/s" + (
            " (the same)." if same else " (a different speed)."
        )
        r = (case or {}).get("particles", {}).get("radius_m")
        if isinstance(r, (int, float)):
            text += f" Its spheres are {2000 * r:g} mm across."
    else:
        text += "; the store does not say at which speed this calibration lifted."
    mu_s, mu_r = (best or {}).get("mu_s"), (best or {}).get("mu_r")
    if isinstance(mu_s, (int, float)) and isinstance(mu_r, (int, float)):
        ps, pr = a["calibrated"]["static_friction"], a["calibrated"]["rolling_resistance"]
        word = "higher than" if mu_s + mu_r > ps + pr else "not higher than"
        text += (
            f" Static friction + rolling resistance = {mu_s + mu_r:.2f}, {word} the paper's {ps + pr:.2f}."
        )
    return text


def katinas2025(aor: Path, sandbin: Path | None = None) -> str:
    """katinas2025: the angle-of-repose calibration and Table 3 (14 elements)."""
    p = paper("katinas2025")
    a = p["angle_of_repose"]
    st = _store(aor)
    best = _best(st)
    # the calibrated point's runs only: with no point yet there is no calib angle to show
    cond = next(iter({r.condition for r in st.records()}), "lift")
    v = _at(st.records(), best, cond, "angle_deg") if best else []
    out = [
        "# katinas2025 beside calib",
        "",
        "## Angle of repose",
        "",
        "| | measured | paper simulation | calib |",
        "|---|---|---|---|",
        f"| angle (deg) | {a['measured_deg']} ± {a['measured_sd_deg']} | {a['simulated_deg']} ± "
        f"{a['simulated_sd_deg']} | {_ms(v)} |",
        f"| static friction | | {a['calibrated']['static_friction']} | {_p(best, 'mu_s')} |",
        f"| rolling resistance | | {a['calibrated']['rolling_resistance']} | {_p(best, 'mu_r')} |",
        "",
        f"calib: {_runs_note(st)}. {_lift_note(a, best, st.get_meta('case'))}",
        "",
    ]
    if sandbin is None or not (Path(sandbin) / "campaign.sqlite").is_file():
        return "\n".join(out)
    sb = _store(sandbin)
    recs = sb.records()
    rows = p["results_table3"]["rows"]
    out += [
        "## Table 3: draught and energy over {:g}-{:g} m of travel".format(
            *p["sand_bin_virtual"]["steady_window_m"]
        ),
        "",
        "| element | exp F (N) | paper sim F | calib F | calib vs exp | paper vs exp | exp E (J) | calib E (J) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    ours: dict[str, float] = {}
    for el, sf, _sse, ef, _ese, _senergy, eenergy, _area in rows:
        f = _at(recs, None, el, "draught_N")
        e = _at(recs, None, el, "energy_J")
        ours[el] = _mean(f)
        out.append(
            f"| {el} | {ef} | {sf} | {_ms(f)} | {_pct(_mean(f), ef)} | {_pct(sf, ef)} | {eenergy} | {_ms(e)} |"
        )
    exp = {r[0]: r[3] for r in rows}
    sim = {r[0]: r[1] for r in rows}

    def rank(d: dict[str, float]) -> str:
        finite = {k: v for k, v in d.items() if math.isfinite(v)}
        return " < ".join(k for k, _ in sorted(finite.items(), key=lambda kv: kv[1]))

    def change(d: dict[str, float]) -> str:
        return ", ".join(f"{k} {_pct(d[k], d['Org'])}" for k in ("N2", "N5", "N1", "N3", "D3"))

    out += [
        "",
        "Ranking, least draught first:",
        "",
        f"- experiment: {rank(exp)}",
        f"- paper simulation: {rank(sim)}",
        f"- calib: {rank(ours)}",
        "",
        "Change from the original element:",
        "",
        f"- experiment: {change(exp)}",
        f"- paper simulation: {change(sim)}",
        f"- calib: {change(ours)}",
        "",
        "The paper's simulation sits 0.9-12.2 % above experiment; its authors blame the printed tool "
        "surface. " + SCALE_NOTE + " With 12 mm spheres the 26-35 mm elements are two to three particles "
        "wide, so shape differences between elements are at the edge of what this scale resolves.",
        "",
    ]
    return "\n".join(out)


def _bin_note(case: dict | None) -> str:
    """The simulated bin and steady window, from the store's case (nothing if unknown)."""
    if not case or "bin" not in case:
        return ""
    b, m = case["bin"], case.get("measure") or {}
    text = f" The simulated bin is {b['length_m']:g} m long and {b['width_m']:g} m wide"
    w = m.get("window_m")
    return text + (f"; draught is averaged over {w[0]:g}-{w[1]:g} m of travel." if w else ".")


def ucgul2020(campaign: Path) -> str:
    """ucgul2020: calibration on test 11, predictions of tests 1-11, furrow areas, trends."""
    p = paper("ucgul2020")
    st = _store(campaign)
    recs = st.records()
    best = _best(st)
    furrow = {r[0]: (r[1], r[2], r[3]) for r in p["furrow_table5"]["rows"]}
    cal_rows = p["calibration_table3"]["rows"]
    chosen = min(cal_rows, key=lambda r: r[5])  # the paper's choice: the smallest error
    m11 = p["calibration_table3"]["derived_measured_test11_kN"]
    out = [
        "# ucgul2020 beside calib",
        "",
        "## Calibration on test 11",
        "",
        f"The paper (Table 3): {len(cal_rows)} trial-and-error runs; restitution {chosen[0]}, yield strength "
        f"{float(chosen[1]) / 1e6:g} MPa; total force {chosen[4]} kN against the measured "
        f"{p['calibration_table3']['measured_total_kN']} kN. calib: {_runs_note(st)}; calibrated {_pt(best)}.",
        "",
        "Test 11 runs of the search beside the paper's trial-and-error runs (Table 3):",
        "",
        "| source | restitution | yield strength (MPa) | draught (kN) | vertical (kN, + up) |",
        "|---|---|---|---|---|",
    ]
    for e, y, dr_kn, vt_kn, _tot, _err in p["calibration_table3"]["rows"]:
        out.append(f"| paper | {e} | {float(y) / 1e6:g} | {dr_kn} | -{vt_kn} |")
    search = sorted(
        (r for r in recs if r.ok and r.phase != "validate" and r.condition == "test11"),
        key=lambda r: (r.params.get("e", 0), r.params.get("Y", 0)),
    )
    for r in search:
        y_mpa = {"Y": r.params["Y"] / 1e6} if isinstance(r.params.get("Y"), float) else {}
        out.append(
            f"| calib ({r.phase}) | {_p(r.params, 'e')} | {_p(y_mpa, 'Y')} | "
            f"{_n(r.measures.get('draught_N', math.nan) / 1e3, fmt='.2f')} | "
            f"{_n(r.measures.get('vertical_N', math.nan) / 1e3, fmt='+.2f')} |"
        )
    out += [
        "",
        "## Tests 1-11 (Table 1), furrow areas (Table 5)",
        "",
        "| test | width (mm) | depth (m) | speed (m/s) | calib draught (N) | calib vertical (N) | "
        "furrow measured (mm²) | paper DEM error | calib furrow (mm²) | calib error |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    draught: dict[int, float] = {}
    for t, w, d, v in p["tests_table1"]["rows"]:
        cond = f"test{t}"
        dr = _at(recs, best, cond, "draught_N")
        vt = _at(recs, best, cond, "vertical_N")
        fa = _at(recs, best, cond, "furrow_area_mm2")
        draught[t] = _mean(dr)
        meas, _dem, err = furrow[t]
        ferr = abs(_mean(fa) - meas) / meas * 100 if fa else math.nan
        out.append(
            f"| {t} | {w} | {d} | {v} | {_ms(dr)} | {_ms(vt)} | {meas} | {err} % | {_ms(fa)} | {_n(ferr, ' %')} |"
        )
    tests = p["tests_table1"]["rows"]
    full = [r for r in tests if r[1] == max(x[1] for x in tests)]  # the full-width body
    speeds, depths = sorted({r[3] for r in full}), sorted({r[2] for r in full})
    by = {(r[2], r[3]): r[0] for r in full}
    sp = [(by[(d, speeds[0])], by[(d, speeds[-1])]) for d in depths]
    dp = [(by[(depths[0], v)], by[(depths[-1], v)]) for v in speeds]
    mt = p["errors_table4"]["measured_trends_pct"]
    out += [
        "",
        "Trends of the draught:",
        "",
        f"- speed {speeds[0]:g} → {speeds[-1]:g} m/s (depth {', '.join(f'{d:g}' for d in depths)} m): measured "
        f"+{mt['speed'][0]} to +{mt['speed'][1]} %; calib "
        + ", ".join(_pct(draught[b], draught[a]) for a, b in sp)
        + ".",
        f"- depth {depths[0]:g} → {depths[-1]:g} m (speed {', '.join(f'{v:g}' for v in speeds)} m/s): measured "
        f"+{mt['depth'][0]} to +{mt['depth'][1]} %; calib "
        + ", ".join(_pct(draught[b], draught[a]) for a, b in dp)
        + ".",
        "",
        f"Test 11's measured draught (~{m11['draught']:.2f} kN) and vertical force (~{m11['vertical_down']:.2f} kN "
        "down) are derived from "
        "Table 4; no other test's measured forces are printed, so the others are compared by their trends. "
        + SCALE_NOTE
        + _bin_note(st.get_meta("case")),
        "",
    ]
    return "\n".join(out)


def write(name: str, folders: list[Path], out: Path) -> Path:
    """The comparison as Markdown at ``out``; for papers with structured data also
    ``out`` with .json (the same numbers) and the PNGs the Markdown links."""
    fn = {"kure2021": kure2021, "katinas2025": katinas2025, "ucgul2020": ucgul2020}.get(name)
    if fn is None:
        raise ValueError(f"unknown paper '{name}'; known: kure2021, katinas2025, ucgul2020")
    out.parent.mkdir(parents=True, exist_ok=True)
    if name == "kure2021":
        import json

        data = kure2021_data(*folders)
        text = kure2021_markdown(data, folders[0])
        png = kure2021_plot(data, out.with_name(out.stem + "_table3.png"))
        if png is not None:
            text += f"\n![Table 3: paper against calib]({png.name})\n"
        out.with_suffix(".json").write_text(json.dumps(data, indent=1, default=str))
    else:
        text = fn(*folders)
    out.write_text(text)
    return out
