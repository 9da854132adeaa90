"""diagnosis.html and its plots: the verdict, where the model misses, the candidates,
the fit before and after, the traces or values before and after."""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from calib.diagnosis.features import FeatureTable  # noqa: E402
from calib.diagnosis.locate import Residuals  # noqa: E402
from calib.pages import png, table, with_unit  # noqa: E402


def trace_plot(out: Path, rec: dict[str, list[pd.DataFrame]], before: dict, after: dict | None) -> str:
    """Draught against travel per condition: recorded (black), before (blue), after (orange)."""
    conds = sorted(rec)
    fig, axes = plt.subplots(1, len(conds), figsize=(4 * len(conds), 3.2), squeeze=False)
    for ax, c in zip(axes[0], conds, strict=True):
        for t in rec.get(c, []):
            ax.plot(t.x_m, t.Fx_N, color="k", lw=0.6, alpha=0.6)
        for t in before.get(c, {}).values():
            ax.plot(t.x_m, t.Fx_N, color="tab:blue", lw=0.8, alpha=0.7)
        for t in (after or {}).get(c, {}).values():
            ax.plot(t.x_m, t.Fx_N, color="tab:orange", lw=0.8, alpha=0.7)
        ax.axvline(0.0, color="grey", lw=0.5, ls=":")
        ax.set_title(c, fontsize=9)
        ax.set_xlabel("travel x (m); x < 0: before the tool touches the bed")
        ax.set_ylabel("draught (N)")
    for colour, label in (("k", "recorded"), ("tab:blue", "before"), ("tab:orange", "after")):
        axes[0][0].plot([], [], color=colour, label=label)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    return png(fig, out / "traces_before_after.png")


def value_plot(out: Path, rec: FeatureTable, before: FeatureTable, after: FeatureTable | None) -> str:
    """Recorded mean ± sd against the simulated means, per observable and condition."""
    keys = sorted(k for k in rec.keys() if k[2] in ("steady", "value"))
    obs = sorted({k[1] for k in keys})
    fig, axes = plt.subplots(1, len(obs), figsize=(4.2 * len(obs), 3.2), squeeze=False)
    for ax, o in zip(axes[0], obs, strict=True):
        ks = [k for k in keys if k[1] == o]
        x = np.arange(len(ks))
        m = [rec.stats(k) for k in ks]
        ax.errorbar(
            x,
            [v[0] for v in m],
            yerr=[v[1] if np.isfinite(v[1]) else 0 for v in m],
            fmt="ks",
            label="recorded ± sd",
        )
        ax.plot(x + 0.1, [before.stats(k)[0] for k in ks], "o", color="tab:blue", label="before")
        if after is not None:
            ax.plot(x + 0.2, [after.stats(k)[0] for k in ks], "o", color="tab:orange", label="after")
        ax.set_xticks(x, [k[0] for k in ks], fontsize=7)
        ax.set_ylabel(with_unit(o))
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    return png(fig, out / "values_before_after.png")


def residual_plot(out: Path, res: Residuals, held: list[str]) -> str:
    """z of every feature, the held-out conditions hatched, |z| = 2 dashed."""
    fig, ax = plt.subplots(figsize=(max(5, 0.4 * len(res.keys)), 3.2))
    colours = ["tab:grey" if k[0] in held else "tab:blue" for k in res.keys]
    ax.bar(range(len(res.keys)), res.z, color=colours)
    for y in (-2, 2):
        ax.axhline(y, color="k", lw=0.5, ls="--")
    ax.set_xticks(range(len(res.keys)), [f"{c}\n{o} {p}" for c, o, p in res.keys], fontsize=6, rotation=90)
    ax.set_ylabel("residual / scatter (z)")
    ax.set_title("grey: held-out conditions (scored only)", fontsize=8)
    fig.tight_layout()
    return png(fig, out / "residuals_by_condition_phase.png")


def write_html(out: Path, result: dict[str, Any], images: list[str]) -> Path:
    """diagnosis.html, self-contained (PNGs inlined)."""
    f = result["fit"]
    top = result["missing_physics"][0]
    rows = [
        {
            "": name,
            **{
                k: f[name].get(k)
                for k in (
                    "rmse",
                    "held_out_rmse",
                    "held_out_rmse_floor",
                    "chi2_per_feature",
                    "held_out_chi2_per_feature",
                )
            },
        }
        for name in ("before", "after")
    ]
    cands = [
        {
            "effect": r["effect"],
            "share of -2 ln L": r.get("share"),
            "k": r.get("k"),
            "BIC gain": r.get("score"),
            "at bound": ", ".join(r.get("at_bound", [])),
            "parameters": ", ".join(f"{k} = {v:.4g}" for k, v in r.get("parameters", {}).items()),
            "evidence": r.get("evidence", ""),
        }
        for r in result["missing_physics"]
    ]
    page = [
        "<!doctype html><html><head><meta charset='utf-8'><title>calib diagnosis</title>",
        "<style>body{font-family:sans-serif;max-width:1150px;margin:2em auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #999;padding:3px 6px;font-size:90%}img{max-width:100%}</style></head><body>",
        "<h1>Diagnosis</h1>",
        f"<p>Mismatch detected: <b>{result['mismatch']['detected']}</b>; missing physics: "
        f"<b>{html.escape(top['effect'])}</b>. {html.escape(top.get('evidence', ''))}</p>",
        f"<p>{html.escape(result['note'])}</p>",
        f"<h2>Fit (fitted: {html.escape(f['before']['units'])}, held out: "
        f"{html.escape(f['before'].get('held_out_units', f['before']['units']))}; "
        f"fitted: {', '.join(f['fitted_conditions'])}; "
        f"held out: {', '.join(f['held_out_conditions']) or 'none'})</h2>",
        table(pd.DataFrame(rows)),
        f"<p>Model: {html.escape(str(result['model']))}</p>",
        "<h2>Where the model misses</h2>",
        table(pd.DataFrame(result["mismatch"]["where"]))
        if result["mismatch"]["where"]
        else "<p>nowhere significant</p>",
        table(pd.DataFrame(result["mismatch"]["trends"])) if result["mismatch"]["trends"] else "",
        "<h2>Candidates</h2>",
        table(pd.DataFrame(cands)),
        *[f"<p>{img}</p>" for img in images],
        "</body></html>",
    ]
    path = out / "diagnosis.html"
    path.write_text("".join(page))
    return path
