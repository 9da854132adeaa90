"""A campaign's report: one self-contained ``report.html`` (PNG plots inlined as data
URIs, so it opens offline and can be mailed) plus the plots as PNG files.

Sections: the declared calibration, the simulated-vs-measured comparison with the
papers' tests (F, Welch, ANOVA), convergence, force traces over the recordings,
parameter sensitivity and the full runs table (like kure2021's Table 3).
"""

from __future__ import annotations

import html
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from calib.doe import Doe, Target  # noqa: E402
from calib.objectives import objective  # noqa: E402
from calib.optimisers import declaration_state, out_of_reach_text  # noqa: E402
from calib.pages import png as _png  # noqa: E402
from calib.pages import table as _table  # noqa: E402
from calib.pages import with_unit as _with_unit  # noqa: E402
from calib.space import point_key, same_point  # noqa: E402
from calib.stats import compare, ols  # noqa: E402
from calib.store import STORE_FILE, RunRecord, Store  # noqa: E402


def _values(recs: list[RunRecord], t: Target) -> list[float]:
    return [
        float(r.measures[t.measure])
        for r in recs
        if r.ok and r.condition == t.condition and t.measure in r.measures
    ]


def _range(r: Any) -> str:
    """'lo - hi' for the model's plausible parameter range."""
    if not r:
        return ""
    return " - ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in r)


def _convergence(recs: list[RunRecord], doe: Doe, out: Path) -> str:
    objs = []
    by_rep: dict[tuple, list[RunRecord]] = {}
    for r in recs:
        if r.phase == "validate":
            continue
        by_rep.setdefault((point_key(r.params), r.replicate), []).append(r)
    for group in by_rep.values():
        vals = {}
        for t in doe.targets:
            v = _values(group, t)
            if v:
                vals[t.name] = v[0]
        objs.append(objective(vals, doe.targets))
    if not objs:
        return "<p>No finished runs yet.</p>"
    fig, ax = plt.subplots(figsize=(6, 3.2))
    y = np.array(objs, float)
    x = np.arange(1, len(y) + 1)
    ok = np.isfinite(y)
    ax.semilogy(x[ok], y[ok] + 1e-6, "o", ms=4, label="one run (replicate)")
    best = np.minimum.accumulate(np.where(ok, y, np.inf))
    ax.semilogy(x, best + 1e-6, "-", label="best single run so far")
    ax.set_xlabel("simulation (in campaign order)")
    ax.set_ylabel("objective: mean z$^2$ (-)")
    ax.legend(fontsize=8)
    return _png(fig, out / "convergence.png")


def _sim_vs_meas(
    recs: list[RunRecord],
    targets: list[Target],
    point: dict | None,
    out: Path,
    name: str,
    phase: str | None = None,
) -> tuple[str, pd.DataFrame]:
    if not targets or point is None:
        return "", pd.DataFrame()
    mine = [r for r in recs if same_point(r.params, point) and (phase is None or r.phase == phase)]
    rows = []
    for t in targets:
        c = compare(_values(mine, t), t.mean, t.sd, t.n)
        rows.append(
            {
                "target": t.name,
                "measure": t.measure,
                "condition": t.condition,
                "measured_mean": t.mean,
                "measured_sd": t.sd,
                "measured_n": t.n,
                "sim_mean": c.sim_mean,
                "sim_sd": c.sim_sd,
                "sim_n": c.sim_n,
                "diff_percent": 100 * (c.sim_mean - t.mean) / t.mean if t.mean else math.nan,
                "F_test_p": c.f_p,
                "welch_t_p": c.welch_p,
                "anova_p": c.anova_p,
            }
        )
    df = pd.DataFrame(rows)
    fig, ax = plt.subplots(figsize=(max(4, 1.2 * len(rows) + 2), 3.2))
    x = np.arange(len(rows))
    ax.errorbar(x - 0.1, df.measured_mean, yerr=df.measured_sd, fmt="s", label="measured (mean ± sd)")
    ax.errorbar(x + 0.1, df.sim_mean, yerr=df.sim_sd.fillna(0), fmt="o", label="simulated (mean ± sd)")
    ax.set_xticks(x, [f"{r['measure']}\n{r['condition']}" for r in rows], fontsize=8)
    ax.legend(fontsize=8)
    ax.set_title("simulated vs measured", fontsize=10)
    return _png(fig, out / f"{name}.png"), df


def _folder_link(run_dir: str, out: Path) -> str:
    if not run_dir:
        return ""
    try:
        rel = Path(run_dir).resolve().relative_to(out.resolve())
    except ValueError:
        rel = Path(run_dir)
    return f'<a href="{html.escape(str(rel))}/">{html.escape(rel.name)}</a>'


def _best_runs(recs: list[RunRecord], point: dict | None, condition: str) -> list[RunRecord]:
    return [
        r
        for r in recs
        if point is not None and same_point(r.params, point) and r.condition == condition and r.ok
    ]


def _panels(
    recs: list[RunRecord], doe: Doe, point: dict | None, has, width: float = 4.2, height: float = 3.2
):
    """One panel per condition whose runs at ``point`` satisfy ``has(run)``: (conditions,
    figure, axes), or ([], None, None) when there is nothing to draw."""
    conds = [c for c in doe.all_conditions() if any(has(r) for r in _best_runs(recs, point, c))]
    if not conds:
        return [], None, None
    fig, axes = plt.subplots(1, len(conds), figsize=(width * len(conds), height), squeeze=False)
    return conds, fig, axes[0]


def _force_traces(recs: list[RunRecord], doe: Doe, point: dict | None, out: Path) -> str:
    """Draught against travel at the calibrated point, every condition, with the steady
    window shaded and a recorded trace or a target's band where the doe has one."""
    conds, fig, axes = _panels(recs, doe, point, lambda r: (Path(r.run_dir) / "force.csv").is_file())
    if not conds:
        return ""
    for ax, c in zip(axes, conds, strict=True):
        runs = _best_runs(recs, point, c)
        for r in runs[:5]:
            f = Path(r.run_dir) / "force.csv"
            if f.is_file():
                d = pd.read_csv(f)
                ax.plot(d["x_m"], d["Fx_N"], lw=0.8, alpha=0.7, label=f"seed {r.replicate}")
        w = runs[0].measures.get("window_m")
        if isinstance(w, list) and len(w) == 2:
            ax.axvspan(w[0], w[1], color="grey", alpha=0.12, label="steady window")
        for t in doe.targets + doe.validation_targets:
            if t.condition != c:
                continue
            if t.trace is not None and "Fx_N" in t.trace:
                ax.plot(t.trace["x_m"], t.trace["Fx_N"], color="k", lw=1, label="recorded")
            elif t.measure == "draught_N":
                ax.axhspan(t.mean - t.sd, t.mean + t.sd, color="tab:green", alpha=0.2, label="measured ± sd")
        ax.set_title(c, fontsize=9)
        ax.set_xlabel("travel x (m)")
        ax.set_ylabel("draught (N)")
        ax.legend(fontsize=6)
    fig.tight_layout()
    return _png(fig, out / "force_traces.png")


def _pile_profiles(recs: list[RunRecord], doe: Doe, point: dict | None, out: Path) -> str:
    """The pile's surface h(r) at the calibrated point with its fitted flank, and the
    measured angle's band drawn through the flank's midpoint."""
    conds, fig, axes = _panels(recs, doe, point, lambda r: "pile_profile_r_m" in r.measures, 4.6, 3.4)
    if not conds:
        return ""
    for ax, c in zip(axes, conds, strict=True):
        for r in _best_runs(recs, point, c)[:5]:
            m = r.measures
            if "pile_profile_r_m" not in m:
                continue
            rr, hh = np.array(m["pile_profile_r_m"]), np.array(m["pile_profile_h_m"])
            (line,) = ax.plot(
                rr * 1e3, hh * 1e3, ".", ms=3, label=f"seed {r.replicate}: {m['angle_deg']:.1f} deg"
            )
            a, b = m.get("pile_flank_m", [math.nan, math.nan])
            if np.isfinite(a) and np.isfinite(b):
                ax.plot(rr * 1e3, (a + b * rr) * 1e3, "-", color=line.get_color(), lw=0.8)
        for t in doe.targets:
            if t.condition == c and t.measure == "angle_deg":
                ax.set_title(f"{c}: measured {t.mean:.2f} ± {t.sd:.2f} deg", fontsize=9)
        ax.set_ylim(bottom=0)
        ax.set_xlabel("radius r (mm)")
        ax.set_ylabel("surface height h (mm)")
        ax.legend(fontsize=6)
    fig.tight_layout()
    return _png(fig, out / "pile_profiles.png")


def _furrows(recs: list[RunRecord], doe: Doe, point: dict | None, out: Path) -> str:
    """The furrow across y at the calibrated point against the same bed before the pass."""
    conds, fig, axes = _panels(recs, doe, point, lambda r: "furrow_y_m" in r.measures)
    if not conds:
        return ""
    for ax, c in zip(axes, conds, strict=True):
        for r in _best_runs(recs, point, c)[:3]:
            m = r.measures
            if "furrow_y_m" not in m:
                continue
            y = np.array(m["furrow_y_m"]) * 1e3
            (line,) = ax.plot(
                y,
                np.array(m["furrow_z_m"]) * 1e3,
                lw=1,
                label=f"after, seed {r.replicate}: {m['furrow_area_mm2']:.0f} mm²",
            )
            if "furrow_z_before_m" in m:
                ax.plot(
                    y,
                    np.array(m["furrow_z_before_m"]) * 1e3,
                    "--",
                    lw=0.8,
                    color=line.get_color(),
                    label="before",
                )
        ax.set_title(c, fontsize=9)
        ax.set_xlabel("across the bin y (mm)")
        ax.set_ylabel("surface z (mm)")
        ax.legend(fontsize=6)
    fig.tight_layout()
    return _png(fig, out / "furrows.png")


def _response_curves(
    axes_row: Any, X: pd.DataFrame, y: pd.Series, doe: Doe, point: dict | None, target: float
) -> None:
    """The surrogate's response (GP mean ± 2 sd, noise-free) along each parameter, the
    others held at the calibrated point (while there is none, at the run nearest the
    target): what the search believed, beside the runs."""
    from calib.optimisers import GaussianProcess

    params = {p.name: p for p in doe.parameters}
    if any(c not in params or params[c].discrete for c in X.columns) or len(y) < 3:
        return
    if point is None:
        point = X.iloc[int(np.argmin(np.abs(y.to_numpy(float) - target)))].to_dict()
    U = np.column_stack([[params[c].to_unit(v) for v in X[c]] for c in X.columns])
    gp = GaussianProcess(U, y.to_numpy(float))
    u0 = np.array([params[c].to_unit(point.get(c, params[c].start or 0.0)) for c in X.columns])
    grid = np.linspace(0.0, 1.0, 60)
    for j, c in enumerate(X.columns):
        Us = np.repeat(u0[None, :], len(grid), axis=0)
        Us[:, j] = grid
        mu, sd = gp.predict(Us)
        xs = [params[c].from_unit(g) for g in grid]
        ax = axes_row[j]
        ax.plot(xs, mu, "-", color="C1", lw=1.2, label="surrogate ± 2 sd (others at the calibrated point)")
        ax.fill_between(xs, mu - 2 * sd, mu + 2 * sd, color="C1", alpha=0.2, lw=0)


def _sensitivity(
    table: pd.DataFrame, doe: Doe, out: Path, point: dict | None = None
) -> tuple[str, pd.DataFrame]:
    pcols = [c for c in table.columns if c.startswith("param:")]
    if table.empty or not pcols or not doe.targets:
        return "", pd.DataFrame()
    fig, axes = plt.subplots(
        len(doe.targets), len(pcols), squeeze=False, figsize=(3.2 * len(pcols), 2.6 * len(doe.targets))
    )
    rows = []
    for i, t in enumerate(doe.targets):
        sub = table[(table.condition == t.condition) & (table.status == "completed")]
        if t.measure not in sub:
            continue
        y = pd.to_numeric(sub[t.measure], errors="coerce")
        X = pd.DataFrame({c[6:]: pd.to_numeric(sub[c].replace("off", 0.0), errors="coerce") for c in pcols})
        ok = y.notna() & X.notna().all(axis=1)
        for j, c in enumerate(X.columns):
            ax = axes[i][j]
            ax.axhspan(
                t.mean - t.sd, t.mean + t.sd, color="0.85", label=f"measured {t.mean:.4g} ± {t.sd:.2g}"
            )
            ax.plot(X[c][ok], y[ok], "o", ms=4, label="simulated runs")
            ax.set_xlabel(c, fontsize=8)
            ax.set_ylabel(_with_unit(t.measure), fontsize=8)
        try:
            _response_curves(axes[i], X[ok], y[ok], doe, point, t.mean)
        except (ValueError, np.linalg.LinAlgError):  # too few distinct points for a GP
            pass
        axes[i][0].legend(fontsize=6)
        if ok.sum() > len(X.columns) + 1:
            Z = (X[ok] - X[ok].mean()) / X[ok].std(ddof=0).replace(0, 1)
            fit = ols(y[ok].to_numpy(), Z.to_numpy())
            for j, c in enumerate(X.columns):
                rows.append(
                    {
                        "measure": t.measure,
                        "condition": t.condition,
                        "parameter": c,
                        "effect_per_sd": fit.params[j + 1],
                        "p_value": fit.pvalues[j + 1],
                        "r_squared": fit.rsquared,
                    }
                )
    fig.tight_layout()
    return _png(fig, out / "sensitivity.png"), pd.DataFrame(rows)


CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0;display:block;overflow-x:auto}td,th{border:1px solid #ccc;padding:2px 6px}
th{background:#eee}img{max-width:100%;margin:0.5em 0}h2{border-bottom:1px solid #ccc}"""


def _calibrated(store: Store, point: dict | None, declared: dict | None) -> list[str]:
    """The calibrated (or best observed) point, how it was reached, and the last
    equivalence test of its verification."""
    parts = ["<h2>Calibrated parameters</h2>"]
    if point:
        state = (
            (
                declaration_state(declared.get("verified", True))
                + " after "
                + str(declared["runs_used"])
                + " simulations: "
                + declared["note"]
            )
            if declared
            else (
                "not declared: " + out_of_reach_text(reach)
                if (reach := store.get_meta("out_of_reach"))
                else "not declared (budget spent); best observed point shown"
            )
        )
        parts.append(f"<p>{html.escape(state)}</p>")
        parts.append(
            _table(
                pd.DataFrame(
                    [
                        {
                            "parameter": k,
                            "value": v,
                            "plausible range": _range((declared or {}).get("uncertainty", {}).get(k)),
                        }
                        for k, v in point.items()
                    ]
                )
            )
        )
    last = (store.get_meta("verifications") or [None])[-1]
    if last:
        from calib.best import verification_text

        parts.append(f"<p>Verification: {html.escape(verification_text(last))}</p>")
    return parts


def _runs_table(table: pd.DataFrame, recs: list[RunRecord], doe: Doe, out: Path) -> str:
    """Every run: parameters, condition, seed, status, time, the targets' measures and a
    link to its run folder."""
    cols = [c for c in table.columns if c not in ("key",)]
    keep = [
        c
        for c in cols
        if c.startswith("param:")
        or c in ("trial", "phase", "condition", "replicate", "status", "wall_s", "message")
        or c in {t.measure for t in doe.targets + doe.validation_targets}
    ]
    runs = table[keep].copy()
    dirs = {r.key: r.run_dir for r in recs}
    # a link from each row to its run folder (relative, so a moved campaign keeps them)
    runs["run folder"] = [
        _folder_link(dirs.get(k, ""), out) for k in (table["key"] if "key" in table else [""] * len(table))
    ]
    return _table(runs, raw=("run folder",))


def write_report(doe: Doe, out_dir: Path) -> Path:
    """Write ``report.html`` and its PNGs into ``out_dir`` from the campaign store."""
    out = Path(out_dir)
    store = Store(out / STORE_FILE, readonly=True)  # a mirror under results/ stays as committed
    recs = store.records()
    table = store.table()
    declared = store.get_meta("declared")
    point = declared["point"] if declared else store.get_meta("best_point")
    figs = out / "plots"
    figs.mkdir(exist_ok=True)
    shared = sum(1 for r in recs if "simulated_by" in r.measures)  # a deck twin's run (batch.share)
    started = len(recs) - shared
    failed = sum(1 for r in recs if not r.ok and "simulated_by" not in r.measures)
    also = f", and {shared} run(s) that took a deck twin's simulation" if shared else ""
    parts = [
        f"<h1>Calibration report: {html.escape(doe.name)}</h1>",
        f"<p>Case <code>{html.escape(str(doe.case.source))}</code>, test "
        f"{html.escape(doe.case.test)}; {started} simulations in the store ({failed} failed){also}, "
        f"optimiser {doe.optimiser['kind']}, design {doe.design['kind']}.</p>",
    ]
    parts += _calibrated(store, point, declared)
    img, df = _sim_vs_meas(recs, doe.targets, point, figs, "sim_vs_measured")
    if img:
        parts += [
            "<h2>Simulated vs measured (fitted targets)</h2>",
            img,
            _table(df),
            "<p>F-test: variances; Welch: unpaired t-test of means (kure2021 Table 4); "
            "ANOVA: one-way, simulation against experiment (katinas2025).</p>",
        ]
    if doe.validation_targets:
        img, df = _sim_vs_meas(recs, doe.validation_targets, point, figs, "validation")
        parts += ["<h2>Validation (conditions not used for fitting)</h2>", img, _table(df)]
    parts += ["<h2>Convergence</h2>", _convergence(recs, doe, figs)]
    for title, img in (
        ("Force against travel at the calibrated point", _force_traces(recs, doe, point, figs)),
        ("The pile's surface and its fitted flank", _pile_profiles(recs, doe, point, figs)),
        ("The furrow against the bed before the pass", _furrows(recs, doe, point, figs)),
    ):
        if img:
            parts += [f"<h2>{title}</h2>", img]
    img, sens = _sensitivity(table, doe, figs, point)
    if img:
        parts += ["<h2>Parameter sensitivity</h2>", img]
        if not sens.empty:
            parts.append(_table(sens))
    if not table.empty:
        parts += ["<h2>All runs</h2>", _runs_table(table, recs, doe, out)]
    page = (
        f"<!doctype html><html><head><meta charset='utf-8'><title>calib report: "
        f"{html.escape(doe.name)}</title><style>{CSS}</style></head><body>{''.join(parts)}</body></html>"
    )
    path = out / "report.html"
    path.write_text(page)
    return path
