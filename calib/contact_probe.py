"""The contact law measured by LIGGGHTS itself: two-body runs beside the target law.

For each interaction of a case (sand-sand, sand-wall, sand-tool) at its nominal particle:

* head-on impacts at :attr:`ProbeSettings.speeds_m_s` (no gravity): the restitution
  (separation over approach speed), the peak overlap (% of r), the loading and
  unloading stiffness fitted to the force-overlap curve, and the time step as a
  fraction of the measured contact time;
* the pair at rest under a load (``load_N``, default 10 particle weights): the cohesive
  force at that overlap, and the rolling torque of epsd2 once the sphere is spun past
  its rolling limit (friction set to 0 in this run, so the torque is rolling alone).

Each figure sits beside the target law's value (:mod:`calib.contact_law`) and the %
difference. ``calib contact CASE [--json]`` prints the report.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from calib.config import OFF, Case
from calib.contact_law import (
    PAIR_LABELS,
    PairGeometry,
    contact_time_s,
    differences,
    interaction,
    rolling_coefficient,
    sphere_mass_kg,
    target,
    timestep_s,
)
from calib.decks import probe_deck, probe_pairs
from calib.parsers import read_log
from calib.runner import run_deck


@dataclass(frozen=True)
class ProbeSettings:
    speeds_m_s: tuple[float, ...] = (0.05, 0.2, 0.5, 1.0, 2.0)
    contact_times: float = 3.0  # run length of an impact, in target contact times
    load_weights: float = 10.0  # default static load, in particle weights
    spin_steps: int = 400  # steps of the rolling-torque run
    timeout_s: float = 120.0


PROBE = ProbeSettings()
G = 9.81


def _pct(measured: float | None, want: float | None) -> float | None:
    if measured is None or want is None or want == 0 or not math.isfinite(measured):
        return None
    return 100.0 * (measured / want - 1.0)


def impact_figures(table: np.ndarray) -> dict[str, float]:
    """From rows (t_s, overlap_m, approach_m_s, Fn_N) of one impact: restitution, peak
    overlap (m), contact duration (s), loading and unloading stiffness (N/m).

    The loading stiffness is the least-squares slope through the origin of F against
    overlap up to the peak; the unloading one the slope after the peak while F > 0.
    A pair still in contact at the end has restitution 0 (it stuck)."""
    t, ov, v, f = table.T
    touching = np.flatnonzero(ov > 0)
    if len(touching) == 0:
        raise ValueError("the bodies never touched: the probe's gap or duration is wrong")
    i0, ipk = touching[0], int(np.argmax(ov))
    after = np.flatnonzero((np.arange(len(ov)) > ipk) & (ov <= 0))
    stuck = len(after) == 0
    i1 = len(ov) - 1 if stuck else after[0]
    load = slice(i0, ipk + 1)
    k_load = float(np.sum(f[load] * ov[load]) / np.sum(ov[load] ** 2))
    un = np.flatnonzero((np.arange(len(ov)) > ipk) & (f > 0) & (ov > 0))
    k_unload = float(np.polyfit(ov[un], f[un], 1)[0]) if len(un) >= 3 else float("nan")
    return {
        "restitution": 0.0 if stuck else float(-v[i1] / v[0]),
        "peak_overlap_m": float(ov[ipk]),
        "contact_s": float(t[i1] - t[i0]),
        "k_load_N_m": k_load,
        "k_unload_N_m": k_unload,
        "stuck": stuck,
    }


def _duration_s(case: Case, pair: str, speed: float, settings: ProbeSettings) -> float:
    p = case["particles"]
    meff = PairGeometry.of(pair, p["radius_m"], p["density_kg_m3"]).meff_kg
    gap = 1e-4 * p["radius_m"]
    return gap / speed + settings.contact_times * contact_time_s(target(case, pair), meff)


def _warnings(outcome) -> list[str]:
    keep = ("rayleigh", "hertz", "time-step", "soft", "lost")
    return [w for w in outcome.warnings if any(k in w.lower() for k in keep)]


def probe_pair(
    case: Case, pair: str, work: Path, settings: ProbeSettings = PROBE, load_N: float | None = None
) -> dict:
    """Measure one interaction; raises RuntimeError naming the run if LIGGGHTS fails."""
    p = case["particles"]
    r = p["radius_m"]
    tgt = target(case, pair)
    meff = PairGeometry.of(pair, r, p["density_kg_m3"]).meff_kg
    out: dict[str, Any] = {
        "restitution_by_speed": {},
        "peak_overlap_pct_r_by_speed": {},
        "target_restitution": tgt.restitution,
        "target_k_load_N_m": tgt.k_load_N_m,
        "target_k_unload_N_m": tgt.k_unload_N_m,
        "target_contact_time_s": contact_time_s(tgt, meff),
    }
    warnings: list[str] = []
    k_load, k_unload, dt_frac = [], [], []
    for v in settings.speeds_m_s:
        deck = probe_deck(case, pair, speed_m_s=v, duration_s=_duration_s(case, pair, v, settings))
        run_dir = work / f"{pair}_v{v:g}"
        outcome = run_deck(deck, run_dir, timeout_s=settings.timeout_s)
        if not outcome.ok:
            raise RuntimeError(
                f"probe {pair} at {v:g} m/s: {outcome.status.value}: {outcome.message} ({run_dir})"
            )
        warnings += _warnings(outcome)
        fig = impact_figures(np.loadtxt(run_dir / "post" / "probe.txt", comments="#", ndmin=2))
        out["restitution_by_speed"][f"{v:g}"] = round(fig["restitution"], 4)
        out["peak_overlap_pct_r_by_speed"][f"{v:g}"] = round(100 * fig["peak_overlap_m"] / r, 4)
        k_load.append(fig["k_load_N_m"])
        k_unload.append(fig["k_unload_N_m"])
        dt_frac.append(deck.meta["dt_s"] / fig["contact_s"] if fig["contact_s"] > 0 else float("nan"))
    out["k_load_N_m"] = float(np.median(k_load))
    out["k_unload_N_m"] = float(np.nanmedian(k_unload)) if np.isfinite(k_unload).any() else None
    out["dt_over_contact_time"] = float(np.nanmax(dt_frac))
    out.update(_static(case, pair, work, settings, load_N, tgt))
    out["liggghts_warnings"] = sorted(set(warnings))
    return out


def _static(case: Case, pair: str, work: Path, settings: ProbeSettings, load_N: float | None, tgt) -> dict:
    p = case["particles"]
    r = p["radius_m"]
    load = load_N or settings.load_weights * sphere_mass_kg(r, p["density_kg_m3"]) * G
    rolling = interaction(case, pair)["rolling_friction"] != OFF
    # spin past the rolling limit early in the run: the epsd2 spring k_r = k1 R*^2 is there
    # at theta = mu R* F / k_r; friction 0 so that the torque is the rolling torque alone
    reff = PairGeometry.of(pair, r, 1.0).reff_m
    mu = rolling_coefficient(case, pair) if rolling else 0.0
    dt = timestep_s(case)
    spin_s = settings.spin_steps * dt
    theta = mu * load / (tgt.k_load_N_m * reff) if rolling else 0.0
    inertia = 0.4 * sphere_mass_kg(r, p["density_kg_m3"]) * r**2
    limit = mu * reff * load
    # fast enough to wind the spring up to the limit (energy), within 5 % of the run,
    # and to keep turning against the limit torque until the run ends
    spin = max(
        4 * theta * math.sqrt(tgt.k_load_N_m * reff**2 / inertia),
        20 * theta / spin_s,
        4 * limit * spin_s / inertia,
        1.0,
    )
    quiet = case.with_values({f"{pair}.friction": 0.0})
    deck = probe_deck(quiet, pair, load_N=load, duration_s=0.0, spin_rad_s=spin, spin_s=spin_s)
    run_dir = work / f"{pair}_static"
    outcome = run_deck(deck, run_dir, timeout_s=settings.timeout_s)
    if not outcome.ok:
        raise RuntimeError(f"probe {pair} at rest: {outcome.status.value}: {outcome.message} ({run_dir})")
    m = read_log(text=(run_dir / "stdout.txt").read_text(errors="replace")).markers
    overlap = load / tgt.k_load_N_m
    f_coh = float(m["FN_ELASTIC"]) - float(m["FN_WITH_COHESION"])
    return {
        "load_N": load,
        "static_overlap_pct_r": 100 * overlap / r,
        "rolling_torque_Nm": abs(float(m["ROLLING_TORQUE"])) if rolling else None,
        "target_rolling_torque_Nm": tgt.rolling_limit_Nm(load) if rolling else None,
        "cohesion_force_N": f_coh,
        "target_cohesion_force_N": tgt.cohesion_J_m3 * _overlap_area_m2(pair, r, overlap),
    }


def _overlap_area_m2(pair: str, r: float, overlap: float) -> float:
    """The contact area of linear cohesion: the circle where the sphere surfaces meet
    (two equal spheres: a^2 = r^2 - (r - delta/2)^2; a wall: a^2 = r^2 - (r - delta)^2)."""
    h = overlap / 2 if pair == "sand_sand" else overlap
    return math.pi * (r**2 - (r - h) ** 2)


def probe(
    case: Case, out_dir: Path | None = None, settings: ProbeSettings = PROBE, load_N: float | None = None
) -> dict:
    """Every interaction of ``case``; the JSON-ready report (see the module docstring)."""
    with tempfile.TemporaryDirectory(prefix="calib_contact_") as tmp:
        work = Path(out_dir) if out_dir else Path(tmp)
        pairs = {PAIR_LABELS[p]: probe_pair(case, p, work, settings, load_N) for p in probe_pairs(case)}
    return {
        "case": str(case.source) if case.source else case["name"],
        "law": case["contact"]["law"],
        "radius_m": case["particles"]["radius_m"],
        "speeds_m_s": list(settings.speeds_m_s),
        "pairs": pairs,
        "differences": differences(case),
    }


def render_report(report: dict) -> str:
    """The report as plain-text tables: measured, target, % difference."""
    lines = [f"contact law '{report['law']}' of {report['case']} (r = {report['radius_m'] * 1000:g} mm)", ""]
    for name, d in report["pairs"].items():
        lines.append(f"{name}")
        lines.append("  impact m/s   restitution (target)     peak overlap % r")
        for v, e in d["restitution_by_speed"].items():
            lines.append(
                f"  {v:>10}   {e:6.3f} ({d['target_restitution']:.3f}, {e - d['target_restitution']:+.3f})"
                f"    {d['peak_overlap_pct_r_by_speed'][v]:8.3f}"
            )
        rows = [
            ("loading stiffness N/m", d["k_load_N_m"], d["target_k_load_N_m"]),
            ("unloading stiffness N/m", d["k_unload_N_m"], d["target_k_unload_N_m"]),
            (
                f"rolling torque N m at {d['load_N']:.3g} N",
                d["rolling_torque_Nm"],
                d["target_rolling_torque_Nm"],
            ),
            (
                f"cohesive force N at {d['static_overlap_pct_r']:.3g} % r",
                d["cohesion_force_N"],
                d["target_cohesion_force_N"],
            ),
        ]
        for label, got, want in rows:
            if got is None and want is None:
                continue
            pct = _pct(got, want)
            lines.append(
                f"  {label:<34} {_g(got):>10}  target {_g(want):>10}"
                + (f"  ({pct:+.1f} %)" if pct is not None else "")
            )
        lines.append(f"  time step / contact time           {d['dt_over_contact_time']:.3f}")
        if d["liggghts_warnings"]:
            lines.append("  LIGGGHTS warned: " + "; ".join(d["liggghts_warnings"]))
        lines.append("")
    if report["differences"]:
        lines.append("what LIGGGHTS does not reproduce of this law:")
        lines += [f"  - {d}" for d in report["differences"]]
    return "\n".join(lines)


def _g(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.4g}"
