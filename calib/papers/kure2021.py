"""kure2021 beside calib: Table 3's replay, the wing-0 calibration and Table 4's four wings
(with Welch's and the F-test), as numbers (comparison.json), Markdown and a picture."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from calib.papers.common import (
    SCALE_NOTE,
    _at_chosen,
    _best,
    _finite,
    _mean,
    _p,
    _runs_note,
    _same,
    _se_of_mean,
    _search_rows,
    _store,
    _v,
    beds_wall_min,
    beds_wall_text,
    chosen_point_text,
    column,
    declaration_flags,
    depth_from,
    depth_from_note,
    paper,
    pyplot,
    save_figure,
)
from calib.papers.goals import goals_markdown, kure2021_goals, kure_sign_steps
from calib.papers.provenance import at_bounds, at_bounds_text, searched_ranges
from calib.stats import compare
from calib.store import STORE_FILE, Store


def kure2021_data(calibration: Path, table3: Path | None = None) -> dict[str, Any]:
    """kure2021's numbers beside calib's, from the stores alone (JSON-ready; None = not run).

    Keys: ``table3`` {run: {paper_N, sim_N, sim_n, sim_se_N, E_MPa, rolling, mu_tool}},
    ``trends`` {name: {paper_pct, sim_pct, sim_se_pct}} (% changes; calib's standard error
    in percentage points), ``wing0_sim_N``, ``wing0_verified_seeds``, ``calibrated``
    (the point), ``runs_note``, ``search`` (the calibration's wing-0 runs before
    validation: phase, params, draught_N, draught_se_N), and ``wings`` {wing: {sim_mean_N, sim_sd_N, sim_n,
    measured_mean_N, measured_sd_N, paper_model_N, paper_p, welch_p, f_p}}."""
    p = paper("kure2021")
    out: dict[str, Any] = {
        "table3": None,
        "table3_wall_min": None,
        "trends": None,
        "calibrated": None,
        "wing0_sim_N": None,
        "wing0_verified_seeds": 0,
        "wings": None,
    }
    if table3 is not None and (Path(table3) / STORE_FILE).is_file():
        out.update(_table3_data(p, _store(table3)))
    if (Path(calibration) / STORE_FILE).is_file():
        st = _store(calibration)
        out.update(_calibration_data(p, st))
        out["depth_from"] = depth_from(st.get_meta("case"))
    elif out["table3"] is None:
        _store(calibration)  # neither campaign exists: say which to run
    _w, measured, measured_sd, *_ = p["validation_table4"]["rows"][0]
    out["goals"] = [g.as_json() for g in kure2021_goals(out, measured, measured_sd)]
    return out


def _table3_data(p: dict[str, Any], st: Store) -> dict[str, Any]:
    """Table 3's replay from its store: per run the paper's and calib's draught (N), the
    summed wall time of the passes and of the beds (min) and the one-input trends
    (:data:`TABLE3_TRENDS`)."""
    recs = st.records()
    rows: dict[str, Any] = {}
    for run, E, rr, mus, _mud, f in p["doe_table3"]["rows"]:
        pt = {
            "E": float(f"{E * 1e6:.3g}"),
            "rolling_resistance": "off" if rr is None else rr,
            "mu_tool": mus,
        }
        runs = [r for r in recs if r.ok and "draught_N" in r.measures and _same(r.params, pt)]
        v = [float(r.measures["draught_N"]) for r in runs]
        se = [float(r.measures.get("draught_se_N") or math.nan) for r in runs]  # nan: not stored
        bed = [
            float(r.measures["bed_bulk_density_kg_m3"])
            for r in runs
            if "bed_bulk_density_kg_m3" in r.measures
        ]
        rows[str(run)] = {
            "E_MPa": E,
            "rolling": "off" if rr is None else rr,
            "mu_tool": mus,
            "paper_N": f,
            "sim_N": _finite(_mean(v)),
            "sim_n": len(v),
            # the mean's standard error from each run's batch means (N)
            "sim_se_N": _se_of_mean(se),
            "bed_kg_m3": _finite(_mean(bed)),  # the bulk density of the bed it ran in
        }

    def trend(a: str, b: str, key: str) -> float | None:
        x, y = rows[a][key], rows[b][key]
        return None if x is None or y is None or x == 0 else 100.0 * (y - x) / x

    def trend_se(a: str, b: str) -> float | None:
        """The standard error (percentage points) of calib's change from run a to b."""
        x, y, sx, sy = (rows[a]["sim_N"], rows[b]["sim_N"], rows[a]["sim_se_N"], rows[b]["sim_se_N"])
        if None in (x, y, sx, sy) or x == 0:
            return None
        return 100.0 / abs(x) * math.sqrt(sy**2 + (y / x) ** 2 * sx**2)

    return {
        "table3": rows,
        "rolling_off_on": _rolling_off_on(rows),
        "table3_wall_min": sum(r.wall_s or 0 for r in recs) / 60,
        "table3_beds": (beds := beds_wall_min(st, recs))[0],
        "table3_beds_wall_min": beds[1],  # of the table3_beds_recorded beds with a record
        "table3_beds_recorded": beds[2],
        # simulations, not table rows: runs 9 and 10 are one input and share one run
        "table3_simulations": sum(1 for r in recs if r.ok and "draught_N" in r.measures),
        "trends": {
            name: {
                "paper_pct": trend(a, b, "paper_N"),
                "sim_pct": trend(a, b, "sim_N"),
                "sim_se_pct": trend_se(a, b),
                "runs": [a, b],
            }
            for name, a, b in TABLE3_TRENDS
        },
    }


def _rolling_off_on(rows: dict[str, Any]) -> dict[str, Any] | None:
    """Table 3's runs without rolling resistance against those with it: the range (min,
    max) of the paper's and calib's draughts (N) and the mean bulk density of calib's beds
    (kg/m³) on each side; None until calib has run both sides."""

    def side(off: bool) -> list[dict[str, Any]]:
        return [r for r in rows.values() if (r["rolling"] == "off") == off]

    def span(rs: list[dict[str, Any]], key: str) -> list[float] | None:
        v = [r[key] for r in rs if r[key] is not None]
        return [min(v), max(v)] if v else None

    off, on = side(True), side(False)
    if span(off, "sim_N") is None or span(on, "sim_N") is None:
        return None
    return {
        f"{k}_{name}": val
        for name, rs in (("off", off), ("on", on))
        for k, val in (
            ("paper_N", span(rs, "paper_N")),
            ("sim_N", span(rs, "sim_N")),
            ("bed_kg_m3", _finite(_mean([r["bed_kg_m3"] for r in rs if r["bed_kg_m3"] is not None]))),
        )
    }


def _rolling_line(r: dict[str, Any], measured_N: float) -> str:
    """Rolling resistance off against on, paper and calib, with what the beds say."""
    sim_rises = r["sim_N_on"][0] > r["sim_N_off"][1]
    beds = (r["bed_kg_m3_on"], r["bed_kg_m3_off"])
    looser = None not in beds and beds[0] < beds[1]
    paper_falls = r["paper_N_on"][1] < r["paper_N_off"][0]
    text = (
        f"- Rolling resistance off against on: the paper's runs without it give {r['paper_N_off'][0]:.0f}-"
        f"{r['paper_N_off'][1]:.0f} N, {r['paper_N_off'][0] / measured_N:.1f}-{r['paper_N_off'][1] / measured_N:.1f} "
        f"times the measured {measured_N} N, and with it {r['paper_N_on'][0]:.0f}-{r['paper_N_on'][1]:.0f} N. "
        f"calib gives {r['sim_N_off'][0]:.0f}-{r['sim_N_off'][1]:.0f} N without and {r['sim_N_on'][0]:.0f}-"
        f"{r['sim_N_on'][1]:.0f} N with it"
    )
    if r["bed_kg_m3_off"] is not None and r["bed_kg_m3_on"] is not None:
        text += (
            f", in beds of {r['bed_kg_m3_off']:.0f} and {r['bed_kg_m3_on']:.0f} kg/m³ "
            "(each bed is poured with its own rolling resistance)"
        )
    text += "."
    if sim_rises and paper_falls:
        text += (
            " Every calib run with rolling resistance draws more than every run without it, "
            + ("though its bed is looser: " if looser else ": ")
            + "spheres that resist rolling lock into a stronger bed, the effect that also steepens their pile. "
            "The paper's fall is the opposite of that, and calib does not reproduce it."
        )
    return text


# Table 3's steps that change one input, as (name, from run, to run). Runs 9 -> 10 change
# only the dynamic tool friction, which LIGGGHTS does not have (calib's run 10 is run 9).
TABLE3_TRENDS = (
    ("E 8 -> 2 MPa, rolling off (runs 1 -> 4)", "1", "4"),
    ("rolling off -> 0.15 at E 2 MPa (runs 4 -> 5)", "4", "5"),
    ("rolling 0.15 -> 0.20 (runs 5 -> 7)", "5", "7"),
    ("E 2 -> 1.9 MPa at rolling 0.15 (runs 5 -> 8)", "5", "8"),
    ("rolling 0.15 -> 0.17 at E 1.9 MPa (runs 8 -> 9)", "8", "9"),
    ("sand-tool static friction 0.5 -> 0.4 (runs 10 -> 11)", "10", "11"),
    ("rolling 0.15 -> 0.14 at E 2 MPa (runs 12 -> 13)", "12", "13"),
    ("E 1.9 -> 1.7 MPa at rolling 0.14 (runs 14 -> 17)", "14", "17"),
    ("rolling 0.14 -> 0.12 at E 1.8 MPa (runs 15 -> 16)", "15", "16"),
)


def _calibration_data(p: dict[str, Any], st: Store) -> dict[str, Any]:
    """The wing-0 calibration and Table 4's validation from the calibration's store: the
    calibrated point, wing 0's verified draught (N) and per wing the Welch and F tests."""
    recs = st.records()
    best = _best(st)
    w0 = _at_chosen(recs, best, "wing0", "draught_N")
    out: dict[str, Any] = {
        "calibrated": best,
        "at_bounds": at_bounds(best, searched_ranges(st)),
        **declaration_flags(st),
        "runs_note": _runs_note(st),
        "search": _search_rows(recs, "wing0", ("draught_N", "draught_se_N")),
        "wing0_sim_N": _finite(_mean(w0)),
        "wing0_verified_seeds": len(w0),
        "wings": {},
    }
    n_meas = p["validation_table4"]["assumed_n"]
    for wing, meas, msd, model, mosd, pp in p["validation_table4"]["rows"]:
        c = compare(_at_chosen(recs, best, f"wing{wing}", "draught_N"), meas, msd, n_meas)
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


def _search_table(rows: list[dict[str, Any]], measured_N: float) -> list[str]:
    """The search's wing-0 runs as a table against the measured draught."""
    if not rows:
        return []
    out = [
        f"The search's runs on wing 0 (measured {measured_N} N):",
        "",
        "| phase | E (MPa) | rolling | mu_tool | draught (N) |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        e = r["params"].get("E")
        se = f" ± {r['draught_se_N']:.1f}" if r["draught_se_N"] is not None else ""
        out.append(
            f"| {r['phase']} | {_v(e / 1e6 if isinstance(e, (int, float)) else None, '.2f')} | "
            f"{_p(r['params'], 'rolling_resistance')} | {_p(r['params'], 'mu_tool')} | "
            f"{_v(r['draught_N'], '.1f')}{se} |"
        )
    return out + [""]


def _trend_text(t: dict[str, Any]) -> str:
    """calib's change with its standard error, and whether it stands out of that noise."""
    pct, se = t["sim_pct"], t.get("sim_se_pct")
    if pct is None:
        return "n/a"
    if se is None:
        return f"{pct:+.1f} %"
    return f"{pct:+.1f} ± {se:.1f} %" + (" (within 2 standard errors)" if abs(pct) < 2 * se else "")


def _signs_line(d: dict[str, Any]) -> str:
    """How many of the steps the sign goal asks about have run and have the paper's sign,
    counting only calib's changes beyond two standard errors (the others cannot tell a
    sign); the same count as the goal's (:func:`kure_sign_steps`)."""
    st = kure_sign_steps(d)
    return (
        f"- Signs: {len(st.ran)} of the {len(st.asked)} one-input steps with a sign in the paper have run "
        f"(rolling off → on excepted, {len(st.unsigned)} with the paper's change 0 % left out); "
        f"{len(st.resolved)} of them move calib's draught by more than two standard errors, "
        f"{len(st.resolved) - len(st.wrong)} of those in the paper's direction."
    )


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
            out.append(f"- {name}: paper {_v(t['paper_pct'], '+.1f', ' %')}, calib {_trend_text(t)}.")
        out.append(_signs_line(d))
        if d.get("rolling_off_on"):
            out.append(_rolling_line(d["rolling_off_on"], w0_mean))
        chosen = str(p["doe_table3"]["chosen_run"])
        rc = d["table3"][chosen]
        out += [
            f"- Run {chosen} (the paper's choice): paper {rc['paper_N']} N, calib {_v(rc['sim_N'], '.1f', ' N')} "
            f"against the measured {w0_mean} N.",
            f"- Wall time: {d.get('table3_wall_min', 0.0):.0f} min of LIGGGHTS summed over the "
            f"{d.get('table3_simulations', 0)} simulations, one at a time"
            + (
                f", {t}"
                if (
                    t := beds_wall_text(
                        d.get("table3_beds", 0), d.get("table3_beds_wall_min"), d.get("table3_beds_recorded")
                    )
                )
                else ""
            )
            + ".",
            "",
        ]
    if d["wings"] is None:
        out += [f"The calibration on wing 0 has not been run ({calibration}).", ""]
        return "\n".join(out + goals_markdown(d["goals"]))
    out += [
        "## Calibration on wing 0",
        "",
        f"The paper: {len(rows3)} manual runs, chosen run {row_c[0]} (E {row_c[1]} MPa, rolling "
        f"{row_c[2] if row_c[2] is not None else 'off'}, sand-tool {row_c[3]}). "
        f"calib: {d['runs_note']}; {chosen_point_text(d['calibrated'], d.get('declared', True), d.get('verified', True))};"
        f" wing 0 {_v(d['wing0_sim_N'], '.1f', ' N')} over {d['wing0_verified_seeds']} seeds."
        f"{at_bounds_text(d.get('at_bounds') or [])}",
        "",
        *_search_table(d.get("search") or [], w0_mean),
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
        f"Measured scatter n = {n_assumed} is assumed (the paper does not print it). "
        + SCALE_NOTE
        + depth_from_note(d.get("depth_from")),
        "",
        *goals_markdown(d["goals"]),
    ]
    return "\n".join(out)


def kure2021_plot(d: dict[str, Any], path: Path) -> Path | None:
    """Table 3: the paper's force and calib's draught per run (PNG), or None if not run."""
    if d["table3"] is None:
        return None
    plt = pyplot()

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
    return save_figure(fig, path)


def kure2021_table4_plot(d: dict[str, Any], path: Path) -> Path | None:
    """Table 4 (PNG): per wing the measured draught, the paper's model and calib's
    validation, each mean ± sd; None if no wing was validated."""
    wings = d.get("wings") or {}
    if not any(w["sim_mean_N"] is not None for w in wings.values()):
        return None
    plt = pyplot()

    x = np.arange(len(wings))

    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.errorbar(
        x - 0.15,
        column(wings, "measured_mean_N"),
        column(wings, "measured_sd_N"),
        fmt="ko",
        capsize=3,
        label="measured",
    )
    ax.errorbar(x, column(wings, "paper_model_N"), column(wings, "paper_model_sd_N"), fmt="^", color="C0", capsize=3,
                label="paper (Rocky)")  # fmt: skip
    ax.errorbar(x + 0.15, column(wings, "sim_mean_N"), column(wings, "sim_sd_N"), fmt="s", color="C3", capsize=3,
                label="calib (LIGGGHTS, reduced)")  # fmt: skip
    ax.set_xticks(x, [f"wing {n}" for n in wings])
    ax.set_ylabel("draught force (N)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    return save_figure(fig, path)
