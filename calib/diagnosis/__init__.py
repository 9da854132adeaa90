"""Diagnosis: where a calibrated model misses the recordings, and which physics it lacks.

:func:`diagnose` reads as its four steps:

1. **Locate** (:mod:`.locate`): the baseline model is simulated at every recorded
   condition; recordings and simulations are reduced to the same features
   (:mod:`.features`), and each residual is tested against the combined, t-widened
   scatter of both sides; trends with the condition variables and the time shift of
   the rise are measured too.
2. **Name** (:mod:`.rank`): every catalogue entry (:mod:`.catalogue`) that has meaning
   for the test is fitted to the residuals of the *fitted* conditions through its
   simulated signature (:mod:`.signatures`) or its measurement-chain transform
   (:mod:`.chain`); forward selection builds the best set; a significant remainder is
   reported as ``unexplained``; :mod:`.verdict` turns that into ranked rows and notes.
3. **Model** (:mod:`.refit`): the named set is re-calibrated with the campaign
   machinery and simulated at every condition.
4. **Write** (:mod:`.render`): diagnosis.json, diagnosis.html and the plots.

Held-out conditions never enter steps 1-3: they are simulated for the baseline and the
re-calibrated model and scored at the end. Simulations of the model (baseline and
signatures) are cached by the model's hash (:mod:`.sims`) and shared by every
diagnosis of it. What can be refused before any simulation (seeds, candidate names,
settings, recordings, the held-out split) is checked by :mod:`.inputs`.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from calib.config import resolve_name
from calib.diagnosis.catalogue import CATALOGUE, TOOL_TESTS, Candidate, entry, for_case, signature_probes
from calib.diagnosis.chain import apply as apply_chain
from calib.diagnosis.chain import gain, lagged, offset
from calib.diagnosis.features import FORCE, FeatureTable, unit_mismatch
from calib.diagnosis.inputs import calibration_doe, check_inputs, split_conditions
from calib.diagnosis.locate import (
    Floors,
    Residuals,
    feature_correlation,
    locate,
    mean_trace,
    residuals,
    time_shift_s,
)
from calib.diagnosis.rank import (
    Evidence,
    Naming,
    name,
    probed,
)
from calib.diagnosis.recordings import Recordings, load_recordings
from calib.diagnosis.refit import Refit, refit, summary
from calib.diagnosis.render import residual_plot, trace_plot, value_plot, write_html
from calib.diagnosis.settings import DiagnosisSettings
from calib.diagnosis.signatures import signature
from calib.diagnosis.sims import (
    Approach,
    DiagnosisMirror,
    SimContext,
    SimSet,
    Simulator,
    default_cache,
    sim_set,
)
from calib.diagnosis.verdict import verdict
from calib.doe import BED_LEVEL, Doe
from calib.errors import CalibError, ConfigError
from calib.jsonable import strict_json
from calib.simulation import preflight_doe, steady_window

__all__ = [
    "CATALOGUE",
    "Candidate",
    "DiagnosisMirror",
    "DiagnosisSettings",
    "Diagnoser",
    "Recordings",
    "calibration_doe",
    "check_inputs",
    "diagnose",
    "gain",
    "lagged",
    "load_recordings",
    "split_conditions",
    "offset",
]


@dataclass
class Diagnoser:
    """A diagnosis of ``doe`` (the calibrated baseline model) against ``recordings``,
    written into ``out``. ``held_out`` conditions are only scored, never fitted;
    ``candidates`` restricts the catalogue; ``cache`` is where the model's simulations
    are kept (default: :func:`sims.default_cache`)."""

    doe: Doe
    recordings: Recordings
    out: Path
    replicates: int = 2
    held_out: list[str] | None = None
    candidates: list[str] | None = None
    jobs: int = 1
    cache: Path | None = None
    settings: DiagnosisSettings = field(default_factory=DiagnosisSettings)
    quiet: bool = False
    mirror: DiagnosisMirror | None = None
    log: list[str] = field(default_factory=list)
    untested: dict[str, str] = field(default_factory=dict)  # deck candidate -> why it was not

    def _say(self, text: str) -> None:
        self.log.append(text)
        if not self.quiet:
            print(text, flush=True)

    # ------------------------------------------------------------------ the steps

    def run(self) -> dict[str, Any]:
        cache = self.cache or default_cache()
        if self.mirror is not None:  # before anything is written
            self.mirror.check(self.out, cache)
        self.out.mkdir(parents=True, exist_ok=True)
        preflight_doe(self.doe)  # once: every sub-campaign below runs on these decks
        self.doe = replace(self.doe, preflighted=True)
        self.sim = Simulator(self.doe, cache, self.replicates, self.jobs, self._say, self.mirror)
        conds, fitted, held = self._conditions()
        self.ctx = self._context(conds)
        rec = self._recorded_features()
        base = self._baseline(conds)
        self._check_units(rec, base.table)
        res_all, res_fit, floor = self._residuals(rec, base.table, fitted)
        mismatch = self._locate(res_fit, base, fitted)
        naming, ev = self._name(res_fit, base, fitted, floor, mismatch["detected"])
        ranked, note = verdict(
            res_fit,
            naming,
            ev,
            mismatch["detected"],
            self.settings.bic_margin,
            self.doe.case.test in TOOL_TESTS,
        )
        model, fix = self._model(ranked, naming, rec, floor, fitted, conds, base)
        after = fix.after if fix else base.table
        res_after = residuals(rec, after, floor, self.settings)
        res_after.corr = res_all.corr
        result = {
            "mismatch": mismatch,
            "missing_physics": ranked,
            "note": " ".join(x for x in [note, self._untested_note(), fix.note if fix else ""] if x),
            "model": model,
            "fit": {
                "before": summary(res_all, fitted, held),
                "after": summary(res_after, fitted, held),
                "criterion": "BIC = -2 ln L (known, t-widened scatter; correlated features) + k ln n_eff",
                "fitted_conditions": fitted,
                "held_out_conditions": held,
            },
            "signatures": probed(ev),
            "untested": dict(self.untested),
            "cost": {"simulations_started": self.sim.started, "cache": str(self.sim.dir)},
            "recordings": {"shape": self.recordings.shape, "file": str(self.recordings.source)},
        }
        self._write(result, res_all, held, rec, base, fix)
        return result

    # ------------------------------------------------------------------ helpers

    def _untested_note(self) -> str:
        if not self.untested:
            return ""
        return "Left out of the naming, their signature runs having failed: " + ", ".join(self.untested) + "."

    def _conditions(self) -> tuple[list[str], list[str], list[str]]:
        return split_conditions(self.doe, self.recordings, self.held_out)

    def _covered_window(self, cond: str, window: tuple[float, float], x_end: float) -> tuple[float, float]:
        """The steady window (m) both sides' features are taken over: the case's, cut
        where the shortest recorded pass of ``cond`` ends; refused below
        ``min_window_coverage`` of it (a recording that misses most of it)."""
        lo, hi = window
        if x_end >= hi:
            return window
        covered = max(x_end - lo, 0.0) / (hi - lo)
        if covered < self.settings.min_window_coverage:
            raise ConfigError(
                f"the recording of condition {cond} ends at x_m {x_end:.3g} m, {100 * covered:.0f} % into "
                f"the steady window {lo:.3g}-{hi:.3g} m (at least {100 * self.settings.min_window_coverage:.0f} % "
                "wanted): record the whole pass, or set diagnosis.min_window_coverage",
                self.recordings.source,
                None,
                "x_m",
            )
        self._say(f"{cond}: the recording ends at {x_end:.3g} m; steady features over {lo:.3g}-{x_end:.3g} m")
        return (lo, x_end)

    def _context(self, conds: list[str]) -> SimContext:
        tool = self.doe.case.test in TOOL_TESTS
        cases = {c: self.doe.case_for(c, {}, 1) for c in conds}
        windows, xmax, speed, approach = {}, {}, {}, {}
        if tool:
            for c in conds:
                speed[c] = float(cases[c]["tool"]["speed_m_s"])
                traces = self.recordings.traces.get(c, [])
                xmax[c] = (
                    float(min(t.x_m.max() for t in traces)) if traces else float(cases[c]["tool"]["travel_m"])
                )
                windows[c] = self._covered_window(c, steady_window(cases[c]), xmax[c])
                pre = [t[t.x_m < 0] for t in traces]
                if pre and all(len(p) >= self.settings.approach_min_samples for p in pre):
                    approach[c] = Approach(
                        float(max(p.x_m.min() for p in pre)), int(np.median([len(p) for p in pre]))
                    )
        values = self.recordings.observables - set(FORCE)
        return SimContext(windows, xmax, speed, approach, values, self.settings)

    def _recorded_features(self) -> FeatureTable:
        r = self.recordings
        if r.shape != "traces":
            table = r.table
        else:
            from calib.diagnosis.features import approach_scatter, trace_features

            table = FeatureTable()
            for c, traces in r.traces.items():
                ses: dict[str, list[float]] = {}
                for i, t in enumerate(traces):
                    table.add(
                        c, f"rec{i}", trace_features(t, self.ctx.windows[c], self.ctx.xmax[c], self.settings)
                    )
                    for obs, se in approach_scatter(t, self.settings).items():
                        ses.setdefault(obs, []).append(se)
                for obs, v in ses.items():
                    table.own_se[(c, obs, "approach")] = float(np.mean(v)) / math.sqrt(len(v))
        if not table.finite():
            raise CalibError(
                f"{r.source}: the recordings give no usable feature (every value is NaN, or no sample lies in a "
                "phase): check the x_m/t_s range against the case's steady window"
            )
        return table

    def _baseline(self, conds: list[str]) -> SimSet:
        self._say(f"baseline: {len(conds)} condition(s) x {self.replicates} seeds (cache {self.sim.dir})")
        recs = self.sim.table("baseline", [{}], conds)
        base = sim_set(recs, {}, self.ctx)
        if not base.table.values:
            msgs = sorted({f"{r.status} {r.failure}: {r.message}"[:200] for r in base.failed})
            raise CalibError(
                f"every baseline simulation failed ({len(recs)} runs), so there is nothing to compare the "
                "recordings with: " + "; ".join(msgs[:3])
            )
        return base

    def _check_units(self, rec: FeatureTable, sim: FeatureTable) -> None:
        """Stop on recordings whose draught is off the baseline's by a unit's factor."""
        if off := unit_mismatch(rec, sim, self.settings.unit_factor):
            cond, r, s = off
            raise CalibError(
                f"{self.recordings.source}: the recorded draught is {abs(r / s):.3g} times the baseline "
                f"model's at every condition (at {cond}: {r:.4g} against {s:.4g} N), more than any missing "
                "physics explains: are the recordings in other units (kN, not N)? calib reads forces in N. "
                "Convert the file and run again (the baseline's runs are cached)"
            )

    def _residuals(
        self, rec: FeatureTable, sim: FeatureTable, fitted: list[str]
    ) -> tuple[Residuals, Residuals, Any]:
        """Residuals of every condition, and those of the fitted ones. The scatter floors
        and the features' correlation come from the fitted conditions alone, so nothing
        of a held-out condition shapes the naming."""
        floor = Floors.of(rec.only(fitted), sim.only(fitted))
        res = residuals(rec, sim, floor, self.settings)
        res.corr = feature_correlation(sim.only(fitted), self.settings.correlation_shrinkage)
        res.corr_raw = feature_correlation(sim.only(fitted), 0.0)
        fit = res.subset([i for i, k in enumerate(res.keys) if k[0] in fitted])
        if not fit.keys:
            raise CalibError(
                "no feature of the fitted conditions is both recorded and simulated (with a scatter): "
                f"recorded {sorted({k[1] for k in rec.keys()})}, simulated {sorted({k[1] for k in sim.keys()})}"
            )
        return res, fit, floor

    def _locate(self, res: Residuals, base: SimSet, fitted: list[str]) -> dict[str, Any]:
        cvals = {
            c: {
                resolve_name(k): float(v)
                for k, v in self.doe.all_conditions()[c].items()
                if isinstance(v, (int, float))
            }
            for c in fitted
        }
        where, trends = locate(res, self.ctx.windows, self.ctx.xmax, cvals, self.settings)
        st = self.settings
        for c in fitted:
            rec_tr, sim_tr = self.recordings.traces.get(c), list(base.traces.get(c, {}).values())
            if not rec_tr or not sim_tr:
                continue
            shift = time_shift_s(mean_trace(rec_tr), mean_trace(sim_tr), self.ctx.speed[c])
            dt = float(np.median(np.diff(sim_tr[0].t_s))) if len(sim_tr[0]) > 1 else 0.0
            if math.isfinite(shift) and abs(shift) > max(st.time_shift_min_s, st.time_shift_min_samples * dt):
                where.append(
                    {
                        "observable": "draught_N",
                        "condition": c,
                        "phase": "rise",
                        "time_shift_s": shift,
                        "z": math.nan,
                    }
                )
        test = res.remainder_test()
        # the global test decides; the located features only describe where: a mismatch
        # spread over many features is one even when no single feature passes Bonferroni
        detected = test.p < st.alpha
        self._say(
            f"residuals: sum z^2 {test.t:.1f} on {len(res.keys)} features (against {test.scale:.2f} x "
            f"chi2 on {test.dof:.1f} degrees of freedom, p {test.p:.3g}); mismatch: {detected}"
        )
        return {
            "detected": detected,
            "where": where,
            "trends": trends,
            "chi2": test.t,
            "chi2_scale": test.scale,
            "features": len(res.keys),
            "effective_features": test.dof,
            "p": test.p,
        }

    def _name(
        self, res: Residuals, base: SimSet, fitted: list[str], floor: Any, detected: bool
    ) -> tuple[Naming | None, Evidence]:
        cands = for_case(self.doe.case, self.candidates)
        deck = [c for c in cands if c.kind == "deck"]
        sigs: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        far: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.untested = {}  # this naming's, not an earlier run's
        if detected and deck:
            pf = self.settings.probe_fraction
            probes = signature_probes(self.doe.case, deck, self.settings)
            self._say(
                f"signatures: {len(deck)} deck candidates x {len(probes) // len(deck)} probe(s) x "
                f"{len(fitted)} condition(s) x {self.replicates} seeds"
            )
            recs = self.sim.table("signatures", [pt for _, _, pt in probes], fitted)
            for c, f, pt in probes:
                own = resolve_name(c.param).startswith(BED_LEVEL)
                ss = sim_set(recs, pt, self.ctx)
                # a feature with no paired difference would read as "no effect there"
                unpaired = [
                    k
                    for k in res.keys
                    if not set(ss.table.values.get(k, {})) & set(base.table.values.get(k, {}))
                ]
                if f == pf and unpaired:
                    self.untested[c.effect] = (
                        f"not tested: {len(ss.failed)} of its signature runs failed, leaving {len(unpaired)} of "
                        f"{len(res.keys)} features without a paired difference (first: {' '.join(unpaired[0])})"
                    )
                    self._say(f"{c.effect}: {self.untested[c.effect]}")
                elif f == pf:
                    sigs[c.effect] = signature(ss.table, base.table, res.keys, floor.sim, own)
                elif not unpaired:  # a far end with failed runs leaves the response linear
                    far[c.effect] = signature(ss.table, base.table, res.keys, floor.sim, own)
            cands = [c for c in cands if c.effect not in self.untested]

        def chain_pred(params: dict[str, float]) -> np.ndarray:
            ft = base.chained(params, self.ctx)
            return np.array([ft.stats(k)[0] for k in res.keys]) - res.sim

        ev = Evidence(res, sigs, chain_pred, self.doe.case, self.recordings.has_vertical, self.settings, far)
        return (name(cands, ev) if detected and cands else None), ev

    def _model(
        self,
        ranked: list[dict[str, Any]],
        naming: Naming | None,
        rec: FeatureTable,
        floor: Any,
        fitted: list[str],
        conds: list[str],
        base: SimSet,
    ) -> tuple[dict[str, Any], Refit | None]:
        top = ranked[0]["effect"]
        if naming is None or naming.chosen is None or top in ("none", "unexplained"):
            return {"effect": "none", "parameters": {}}, None
        chosen = naming.chosen
        fix = refit(
            self.sim, self.ctx, rec, floor, chosen.parameters, fitted, conds, base, self.out, self.settings
        )
        self._say(f"model: {'+'.join(chosen.effects)} {fix.point or ''} {fix.chain or ''}".rstrip())
        return {
            "effect": "+".join(chosen.effects),
            "members": chosen.effects,
            "parameters": {**fix.point, **fix.chain},
            "fitted_parameters": chosen.parameters,
            "declared": fix.declared,
            "refit_runs": fix.runs,
            "why": {e: entry(e, self.doe.case).why for e in chosen.effects},
        }, fix

    def _write(self, result, res_all, held, rec, base, fix) -> None:
        (self.out / "diagnosis.json").write_text(strict_json(result, indent=1))
        images = [residual_plot(self.out, res_all, held)]
        if self.recordings.shape == "traces":
            after = None
            if fix is not None:
                after = {
                    c: {k: apply_chain(t, fix.chain) for k, t in v.items()}
                    for c, v in fix.sims.traces.items()
                }
            images.append(trace_plot(self.out, self.recordings.traces, base.traces, after))
        else:
            images.append(value_plot(self.out, rec, base.table, fix.after if fix else None))
        write_html(self.out, result, images)
        if self.mirror is not None:  # beside the mirrored runs, the verdict they gave
            self._copy_to_mirror()

    def _copy_to_mirror(self) -> None:
        """diagnosis.json, .html and the PNGs into the mirror; a failed copy (a full disk)
        is said, not raised: the diagnosis itself is written in ``out``."""
        files = [self.out / "diagnosis.json", self.out / "diagnosis.html", *sorted(self.out.glob("*.png"))]
        try:
            self.mirror.root.mkdir(parents=True, exist_ok=True)
            for f in files:
                shutil.copy2(f, self.mirror.root / f.name)
        except OSError as exc:
            self._say(f"warning: the diagnosis was not copied to the mirror {self.mirror.root}: {exc}")


def diagnose(
    doe: Doe,
    recordings: str | Path,
    out: str | Path,
    *,
    replicates: int = 2,
    held_out: list[str] | None = None,
    candidates: list[str] | None = None,
    jobs: int = 1,
    cache: str | Path | None = None,
    settings: DiagnosisSettings | None = None,
    quiet: bool = False,
    mirror: DiagnosisMirror | None = None,
) -> dict[str, Any]:
    """Library entry point of ``calib diagnose``: returns what diagnosis.json holds.
    ``mirror``: where a copy of its runs' stores and of the diagnosis is kept."""
    settings, rec = check_inputs(
        doe, recordings, replicates=replicates, held_out=held_out, candidates=candidates, settings=settings
    )
    return Diagnoser(
        doe,
        rec,
        Path(out),
        replicates=replicates,
        held_out=held_out,
        candidates=candidates,
        jobs=jobs,
        cache=Path(cache) if cache else None,
        settings=settings,
        quiet=quiet,
        mirror=mirror,
    ).run()
