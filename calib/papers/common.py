"""What every paper comparison shares: the paper's transcribed tables, a campaign's store,
its calibrated point, and the formatting of numbers with their units."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from calib.beds import bed_wall_s
from calib.config import resolve_name
from calib.optimisers import declaration_state, out_of_reach_reason
from calib.resources import cases_dir
from calib.space import same_point
from calib.store import CampaignState, RunRecord, Store, store_in


def paper(name: str) -> dict[str, Any]:
    return yaml.safe_load((cases_dir() / name / "paper.yaml").read_text())


def _store(folder: Path) -> Store:
    db = store_in(folder, "run its make target first")
    return Store(db, readonly=True)  # a comparison built from results/ leaves its stores as committed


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


def _at_chosen(recs: list[RunRecord], point: dict | None, condition: str, measure: str) -> list[float]:
    """:func:`_at` at a campaign's chosen point; nothing before it has one (a mean over
    the search's points would read as the calibrated model's)."""
    return [] if point is None else _at(recs, point, condition, measure)


def _sd(v: list[float]) -> float | None:
    """Sample sd (ddof=1) of a measure over runs; None below two runs."""
    return float(np.std(v, ddof=1)) if len(v) > 1 else None


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _search_rows(recs: list[RunRecord], condition: str, measures: tuple[str, ...]) -> list[dict[str, Any]]:
    """A calibration's runs at ``condition`` before validation, in the order they ran:
    ``phase``, ``params`` and each of ``measures`` (None where the run has no finite value)."""
    return [
        {
            "phase": r.phase,
            "params": dict(r.params),
            **{m: _finite(float(r.measures[m])) if _number(r.measures.get(m)) else None for m in measures},
        }
        for r in recs
        if r.ok and r.phase != "validate" and r.condition == condition
    ]


def _se_of_mean(ses: list[float]) -> float | None:
    """The standard error of a mean over runs, from each run's own standard error (its
    batch means; same unit); None without runs or when one is missing."""
    if not ses or not all(math.isfinite(x) for x in ses):
        return None
    return math.sqrt(sum(x * x for x in ses)) / len(ses)


def values_by_point(recs: list[RunRecord], keep: Any, measure: str) -> list[tuple[dict, list[float]]]:
    """(point, values of ``measure``) per point of the finished runs that ``keep(run)``
    selects, in the order the points first ran."""
    out: list[tuple[dict, list[float]]] = []
    for r in recs:
        if not (r.ok and keep(r) and _number(r.measures.get(measure))):
            continue
        row = next((g for g in out if same_point(g[0], r.params)), None)
        if row is None:
            row = (dict(r.params), [])
            out.append(row)
        row[1].append(float(r.measures[measure]))
    return out


def repeats_at_points(
    recs: list[RunRecord], condition: str, measure: str, label: str
) -> dict[str, list[float]]:
    """``measure`` of ``condition`` per point run at two or more seeds (a verification's
    seeds), keyed '5 seeds of <label> at one point' (and ', 2', ', 3' after the first) in
    the order they ran: more groups for :func:`seed_scatter` than the chosen point alone
    gives."""
    many = [v for _, v in values_by_point(recs, lambda r: r.condition == condition, measure) if len(v) > 1]
    return {
        f"{len(v)} seeds of {label} at one point" + (f", {i + 1}" if i else ""): v for i, v in enumerate(many)
    }


def seed_scatter(groups: dict[str, list[float]]) -> dict[str, Any] | None:
    """The seed-to-seed scatter of a flow, pooled over its items run at two or more seeds
    (an element, a test): ``cv`` the pooled coefficient of variation (sd as a fraction of
    each item's mean, so items of different force share it), ``dof`` its degrees of
    freedom (seeds less items) and ``items`` the items it comes from; None when no item
    has two seeds. It lets a one-seed item have an interval: the spread its seed would
    have shown had it been run again."""
    rows = {k: np.asarray(v, float) for k, v in groups.items() if len(v) > 1 and np.mean(v) != 0}
    if not rows:
        return None
    ss = sum(float(np.sum((x / x.mean() - 1) ** 2)) for x in rows.values())
    dof = sum(len(x) - 1 for x in rows.values())
    return {"cv": math.sqrt(ss / dof), "dof": dof, "items": list(rows)}


def _msn(mean: float | None, sd: float | None, n: int) -> str:
    """``mean ± sd (n=…)`` from numbers already reduced (a comparison's data dict);
    n/a without runs, no sd below two."""
    if not n or mean is None:
        return "n/a"
    return f"{mean:.1f} ± {sd:.1f} (n={n})" if n > 1 and sd is not None else f"{mean:.1f} (n={n})"


def _pct(a: float, b: float) -> str:
    return "n/a" if not (math.isfinite(a) and math.isfinite(b)) or b == 0 else f"{100 * (a - b) / b:+.1f} %"


def _p(point: dict | None, name: str) -> str:
    v = (point or {}).get(name)
    return f"{v:.3g}" if isinstance(v, float) else "n/a" if v is None else str(v)


def _pt(point: dict | None) -> str:
    """A point as 'E 1.5 MPa, mu_r 0.14': each value with its unit, from the case key its
    name stands for (a stress in MPa, an energy density in kJ/m³)."""
    return ", ".join(_with_unit(k, (point or {})[k]) for k in (point or {})) or "n/a"


def chosen_point_text(point: dict | None, declared: bool, verified: bool = True) -> str:
    """A campaign's chosen point as a comparison names it: 'calibrated E 1.5 MPa, ...'
    once declared and verified on fresh seeds, 'a candidate, not verified on fresh seeds:
    ...' when declared unverified (trial and error, or no verification replicates), else
    'best point so far, not declared: ...' (an unfinished or undeclared search has an
    estimate, not a calibration)."""
    if point is None:
        return "no point chosen yet"
    if not declared:
        return "best point so far, not declared: " + _pt(point)
    return ("calibrated " if verified else declaration_state(False) + ": ") + _pt(point)


def declaration_flags(store: Store) -> dict[str, bool]:
    """``declared`` (the search declared a point) and ``verified`` (an equivalence test
    on fresh seeds passed it; False for a candidate and for an undeclared search), as a
    comparison.json holds them. Stores declared before ``verified`` was kept count as
    verified: only verifying optimisers wrote them."""
    d = store.get_meta("declared")
    return {"declared": d is not None, "verified": bool(d) and bool(d.get("verified", True))}


#: case-key unit suffix -> (scale, unit) a comparison prints the value in
_PRINT_UNITS = {"_Pa": (1e-6, "MPa"), "_J_m3": (1e-3, "kJ/m³")}


def _with_unit(name: str, v: Any) -> str:
    key = resolve_name(name)  # an unknown name stands for itself
    for suffix, (scale, unit) in _PRINT_UNITS.items():
        if key.endswith(suffix) and _number(v):
            return f"{name} {v * scale:.3g} {unit}"
    return f"{name} {_p({name: v}, name)}"


def _mean(v: list[float]) -> float:
    return float(np.mean(v)) if v else math.nan


def _runs_note(store: Store) -> str:
    recs = store.records()
    d = store.get_meta("declared")
    wall = sum(r.wall_s or 0 for r in recs)
    unfinished = store.state() in (CampaignState.RUNNING, CampaignState.STOPPED)
    if d:
        used = declaration_state(d.get("verified", True)) + f" after {d['runs_used']} simulations"
    elif reach := store.get_meta("out_of_reach"):
        # the search's verdict stands even while its validation runs go on
        used = "not declared, the search stopped early (" + out_of_reach_reason(reach) + ")"
        used += "; the campaign is unfinished (it resumes from this store)" if unfinished else ""
    elif unfinished:
        used = "the campaign is unfinished (stopped or still running; it resumes from this store)"
    else:
        used = "not declared within the budget"
    shared = sum(1 for r in recs if "simulated_by" in r.measures)  # took a deck twin's run
    also = f" (and {shared} run(s) that took a deck twin's simulation)" if shared else ""
    return (
        f"{len(recs) - shared} simulations in the store{also}, {used}; summed LIGGGHTS wall time "
        f"{wall / 60:.1f} min" + _beds_note(store, recs)
    )


def _beds_note(store: Store, recs: list[RunRecord]) -> str:
    text = beds_wall_text(*beds_wall_min(store, recs))
    return f" for the passes, {text}" if text else ""


def beds_wall_text(n: int, minutes: float | None, recorded: int | None = None) -> str:
    """'and 20.6 min for its 1 bed', 'and 41.2 min for 2 of its 3 beds (the other 1 has no
    record here)' or that no bed's time is recorded; '' without beds. ``recorded``: how many
    of the ``n`` beds ``minutes`` covers (all when None)."""
    if not n:
        return ""
    beds = f"{n} bed" + ("s" if n > 1 else "")
    recorded = n if recorded is None else recorded
    if minutes is None or not recorded:
        return f"and the time of its {beds} is not recorded here"
    if recorded == n:
        return f"and {minutes:.1f} min for its {beds}"
    missing = n - recorded
    return (
        f"and {minutes:.1f} min for {recorded} of its {beds} "
        f"(the other {missing} {'has' if missing == 1 else 'have'} no record here)"
    )


def beds_wall_min(store: Store, recs: list[RunRecord]) -> tuple[int, float | None, int]:
    """How many beds ``recs`` stood on, the LIGGGHTS wall time (min) that making those
    with a record took (None when none has one), and how many have one. A bed is poured
    once per campaign folder; its time is in its record (``beds/<id>/bed.json``), not in
    any run's."""
    ids = sorted({i for r in recs if (i := r.measures.get("bed_id"))})
    # a flow's campaigns share beds (kure2021's Table 3 replay stands on the calibration's),
    # and a published store may come without the records its sibling holds
    folders = [store.path.parent / "beds", *sorted(store.path.parent.parent.glob("*/beds"))]
    walls = [next((w for f in folders if (w := bed_wall_s(f, i)) is not None), None) for i in ids]
    known = [w for w in walls if w is not None]
    return len(ids), (sum(known) / 60 if known else None), len(known)


def verifications(store: Store, measure: str) -> list[dict[str, Any]]:
    """Every verification point of a campaign, from its store alone, in the order they
    ran: ``point`` (parameter values), ``n`` finished seeds, ``mean`` and ``sd`` of
    ``measure`` over them (its units; sd None below 2 seeds). What an unfinished
    calibration has shown so far, and what a declared one was declared on."""
    return [
        {
            "point": pt,
            "n": len(v),
            "mean": float(np.mean(v)),
            "sd": float(np.std(v, ddof=1)) if len(v) > 1 else None,
        }
        for pt, v in values_by_point(store.records(), lambda r: r.phase == "verify", measure)
    ]


def verifications_note(rows: list[dict[str, Any]], unit: str) -> str:
    """The verification points as one sentence (empty when there are none)."""
    if not rows:
        return ""
    parts = [
        f"({_pt(v['point'])}) {v['n']} seed(s), {v['mean']:.2f}"
        + (f" ± {v['sd']:.2f}" if v["sd"] is not None else "")
        + f" {unit}"
        for v in rows
    ]
    return "Verification points (mean ± sd over their fresh seeds): " + "; ".join(parts) + "."


def side_walls(recs: list[RunRecord]) -> dict[str, Any] | None:
    """How close a bin's side walls came to the soil the tool moved, over a campaign's
    finished runs: the largest rise of the surface at a side wall (mm), the wall's gap
    from the tool (mm), and how many of the runs carry a confinement warning; None
    without bin runs."""
    runs = [r for r in recs if r.ok and _number(r.measures.get("side_wall_heave_m"))]
    if not runs:
        return None
    top = max(runs, key=lambda r: r.measures["side_wall_heave_m"])
    gap = top.measures.get("side_wall_gap_m")
    return {
        "max_heave_mm": 1e3 * float(top.measures["side_wall_heave_m"]),
        "gap_mm": 1e3 * float(gap) if _number(gap) else None,
        "runs_warned": sum(1 for r in runs if r.measures.get("confinement_warning")),
        "runs": len(runs),
    }


def side_walls_note(w: dict[str, Any] | None) -> str:
    """:func:`side_walls` as a sentence (empty when no run was warned)."""
    if not w or not w["runs_warned"]:
        return ""
    gap = f", {w['gap_mm']:.0f} mm from the tool" if w["gap_mm"] is not None else ""
    return (
        f" In {w['runs_warned']} of {w['runs']} passes the surface rose at a side wall (up to "
        f"{w['max_heave_mm']:.0f} mm{gap}): the walls may carry part of the load, so the measures "
        "may differ from an unconfined bed's; a pass in a wider bin (bin.width_m) tells how much."
    )


SCALE_NOTE = (
    "Reduced scale (coarser spheres, a smaller bin, fewer particles across the tool) is the "
    "likely cause of differences in absolute force; trends and rankings are the fairer test."
)


def _finite(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _v(x: float | None, fmt: str = ".1f", unit: str = "") -> str:
    return "n/a" if x is None else format(x, fmt) + unit


def _same(a: dict, b: dict) -> bool:
    for k, v in b.items():
        x = a.get(k)
        if isinstance(v, float) and isinstance(x, (int, float)):
            if not math.isclose(v, x, rel_tol=1e-6):
                return False
        elif str(x) != str(v):
            return False
    return True


def _bin(case: dict | None) -> dict[str, Any] | None:
    """The simulated bin (m) and steady window (m of travel) of the case stored with a
    campaign: ``length_m``, ``width_m``, ``window_m`` (None if unknown); None without a bin."""
    if not case or "bin" not in case:
        return None
    w = (case.get("measure") or {}).get("window_m")
    return {
        "length_m": case["bin"]["length_m"],
        "width_m": case["bin"]["width_m"],
        "window_m": list(w) if w else None,
        "depth_from": depth_from(case),
    }


def _bin_note(b: dict[str, Any] | None) -> str:
    """The simulated bin and steady window (from :func:`_bin`) as a sentence; empty if unknown."""
    if not b:
        return ""
    text = f" The simulated bin is {b['length_m']:g} m long and {b['width_m']:g} m wide"
    w = b["window_m"]
    text += f"; draught is averaged over {w[0]:g}-{w[1]:g} m of travel." if w else "."
    return text + depth_from_note(b.get("depth_from"))


def depth_from(case: dict | None) -> str | None:
    """How a stored campaign's case placed the tool (``tool.depth_from``); 'bed' for a
    store written before the key existed; None without a tool."""
    if not case or "tool" not in case:
        return None
    return case["tool"].get("depth_from", "bed")


def depth_from_note(how: str | None) -> str:
    """A sentence for a comparison whose runs took the tool's depth from the whole bed's
    mean surface; empty for the default (the surface in the tool's path)."""
    if how != "bed":
        return ""
    return (
        " The tool's depth was taken from the whole bed's mean surface (`tool.depth_from: bed`), "
        "which sits lower than the soil in its path, so the tool cut deeper than the test's "
        "depth (docs/cases.md, Conventions)."
    )


def pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend (files, no display), imported only when a
    comparison draws a figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def column(rows: dict[str, dict[str, Any]], key: str, scale: float = 1.0) -> np.ndarray:
    """``rows[name][key] * scale`` for each name, in ``rows``' order; NaN where the value
    is missing or None (a row that has not run)."""
    return np.array([np.nan if r.get(key) is None else r[key] * scale for r in rows.values()], float)


def save_figure(fig: Any, path: Path) -> Path:
    """Lay out, write (PNG, 120 dpi) and close a matplotlib figure; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
