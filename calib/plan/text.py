"""The plan as ``calib run --dry-run`` prints it."""

from __future__ import annotations

from calib.plan.estimate import CampaignPlan, RunCost
from calib.space import point_text

NEXT_SHOWN = 3  # next runs the dry run lists


def _span(lo: float, hi: float) -> str:
    return f"{lo:.0f} min" if round(lo) == round(hi) else f"{lo:.0f}-{hi:.0f} min"


def _hours_span(lo: float, hi: float) -> str:
    if hi >= 90:
        return f"{lo / 60:.1f} h" if round(lo / 6) == round(hi / 6) else f"{lo / 60:.1f}-{hi / 60:.1f} h"
    return _span(lo, hi)


def _cost_lines(costs: tuple[RunCost, ...], scale: float) -> list[tuple[str, float, float, str]]:
    """(condition names, low min, high min, where) with the conditions of equal cost and
    points on one line."""
    groups: dict[tuple, list[str]] = {}
    for c in costs:
        lo, hi = round(c.low_min * scale, 1), round(c.high_min * scale, 1)
        where = f" ({point_text(c.low_point)} to {point_text(c.high_point)})" if c.low_point else ""
        if c.low_point and c.low_point == c.high_point:
            where = f" (at {point_text(c.low_point)})"
        groups.setdefault((lo, hi, where), []).append(c.condition)
    return [(", ".join(names), lo, hi, where) for (lo, hi, where), names in groups.items()]


def walltime_lines(p: CampaignPlan, jobs: int, walltime_min: float, deadline: bool = False) -> list[str]:
    """What a ``--walltime`` (``deadline`` False) or what is left until an ``--until``
    (True) of ``walltime_min`` minutes lets the plan's runs do, ``jobs`` at a time. Runs
    are priced at the box's dearest corner (a bed to pour with the first run on it),
    so the answer is an upper bound: all of it fits when even the worst packing of the
    runs onto the jobs (their sum over ``jobs`` plus the dearest one, Graham's bound for
    runs started as slots free) ends in time; none of it is started by a walltime shorter
    than the dearest run, which stops the campaign with exit 1 (under ``--until``, exit 3)."""
    if not p.runs_left:
        return []
    what = "until the --until deadline" if deadline else "--walltime"
    given = f"{what} ({_hours_span(walltime_min, walltime_min)})"
    scale = p.applied_scale
    costs = (list(p.fitting) if p.design_left or p.search_left else []) + (
        list(p.validation) if p.validation_left else []
    )
    dearest = max(costs, key=lambda c: c.high_min, default=None)
    bed_min = p.beds_left_min / p.beds_left * scale if p.beds_left else 0.0
    run_min = dearest.high_min * scale + bed_min if dearest is not None else 0.0
    with_bed = " with a bed to pour" if bed_min else ""
    _, hi = p.left_min
    if dearest is not None and run_min > walltime_min:
        start = (
            "it would not start before the deadline, and the campaign would stop there with exit 3"
            if deadline
            else "were it that long it would never start, and the campaign would stop with exit 1. "
            "Give a longer --walltime, or none"
        )
        return [
            f"  {given}: a run of {dearest.condition} may take up to {_hours_span(run_min, run_min)}"
            f"{with_bed} (the box's dearest corner), longer than that: {start}"
        ] + _at_next_line(p, jobs, walltime_min, bed_min)
    worst = hi / jobs + (1 - 1 / jobs) * run_min  # the sum shared by the jobs, plus the dearest run
    at_most = f"at most {_hours_span(hi / jobs, hi / jobs)} with {jobs} at a time"
    if worst <= walltime_min:
        return [f"  {given}: all of it fits ({at_most}, the dearest run {_hours_span(run_min, run_min)})"]
    if hi / jobs <= walltime_min:
        return [
            f"  {given}: all of it may fit ({at_most}), but runs of up to {_hours_span(run_min, run_min)}"
            f"{with_bed} may leave the last unstarted; then the campaign stops at its walltime with "
            "exit 3 and the same command resumes it"
        ] + _at_next_line(p, jobs, walltime_min, bed_min)
    return [
        f"  {given}: not all of it fits ({at_most}); the campaign stops at its walltime with exit 3 "
        "and the same command resumes it"
    ] + _at_next_line(p, jobs, walltime_min, bed_min)


def _at_next_line(p: CampaignPlan, jobs: int, walltime_min: float, bed_min: float) -> list[str]:
    """Where the bound at the box's dearest corner leaves doubt: the same question with
    every run left at the point the search asks next (or the chosen point), which is
    where the campaign is, though the search may move (minutes of one core, scaled)."""
    likely = p.left_at_next_min
    n_fit = len(p.fitting)
    # the fitting conditions' runs, then the validation's: only the phases still to run
    ahead = (list(p.at_next[:n_fit]) if p.design_left or p.search_left else []) + (
        list(p.at_next[n_fit:]) if p.validation_left else []
    )
    if likely is None or not ahead:
        return []
    run = max(c.low_min for c in ahead) * p.applied_scale + bed_min
    where = "the next search point" if p.search_left else "the chosen point"
    worst = likely / jobs + (1 - 1 / jobs) * run
    if run > walltime_min:
        verdict = f"even there a run may take {_hours_span(run, run)}, longer than that"
    elif worst <= walltime_min:
        verdict = "there all of it fits"
    elif likely / jobs <= walltime_min:
        verdict = "there all of it may fit"
    else:
        verdict = "there not all of it fits either"
    return [
        f"    at {where} (about {_hours_span(likely / jobs, likely / jobs)} with {jobs} at a time, "
        f"runs of up to {_hours_span(run, run)}): {verdict}"
    ]


def format_plan(p: CampaignPlan, jobs: int, walltime_min: float | None = None, deadline: bool = False) -> str:
    """The plan as the lines ``calib run --dry-run`` prints; with ``walltime_min``, what
    that walltime lets it do (:func:`walltime_lines`)."""
    scale = p.applied_scale
    lines = [f"plan of {p.name} ({p.source}): no error found before LIGGGHTS; nothing was run"]
    if p.case_changes:
        lines.append(
            "  warning: the case differs from the one the store last ran ("
            + "; ".join(p.case_changes)
            + "): runs made with the old one are not reused; a forgotten --params-from or --set? "
            "(calib status shows the last command)"
        )
    runs = f"  simulations: up to {p.budget} in the budget ({p.design_runs} of them the design"
    runs += ", then the search and its verification seeds)" if p.searches else ")"
    if p.validation_runs:
        runs += f", then {p.validation_runs} validation runs at the chosen point"
    lines.append(runs)
    if p.stored:
        stale = p.stored - p.reusable - p.retried
        other = f" ({p.retried} timed out and run again)" if p.retried else ""
        other += (
            f" ({stale} of them ran another case, LIGGGHTS build or calib version: not reused)"
            if stale
            else ""
        )
        left = f"{p.design_left} design, {p.search_left} search and verification"
        left += f", {p.validation_left} validation" if p.validation_runs else ""
        decl = "; the search has declared" if p.declared else ""
        decl += (
            "; it finished with this doe and engine (calib run writes its answer again)"
            if p.concluded
            else ""
        )
        lines.append(f"  the store holds {p.stored} finished runs{other}{decl}; left to run: {left}")
    if p.scale is not None and p.scale_range is not None:
        lines.append(
            f"  its {p.scale_runs} completed runs took {p.scale_range[0]:.1f}-{p.scale_range[1]:.1f} "
            f"times their deck estimate (median {p.scale:.1f}): the times below are scaled by it"
        )
    else:
        lines.append(
            f"  no completed run to scale by yet: times are deck estimates (steps x particles at an "
            f"idle core's rate) x {scale:g}, what a walltime assumes; the reduced flows' runs here "
            "took 1.4-3.1 times them (docs/benchmarks.md)"
        )
    if p.search_left:
        lines += [
            f"  one search run of {names}: {_span(lo, hi)}{where}"
            for names, lo, hi, where in _cost_lines(p.fitting, scale)
        ]
    if p.design_left:
        runs = "the design run" if p.design_left == 1 else f"the {p.design_left} design runs"
        lines.append(f"  {runs} left: {p.design_left_min * scale:.0f} min")
    if p.shared_left:
        lines.append(
            f"  {p.shared_left} more run(s) of conditions with an earlier one's decks take that run's "
            "result (one simulation): not counted above"
        )
    if p.validation_left:
        lines += [
            f"  one validation run of {names}: {_span(lo, hi)}{where}"
            for names, lo, hi, where in _cost_lines(p.validation, scale)
        ]
    if p.beds_left:
        lines.append(
            f"  beds to pour (one per seed, shared by its runs): {p.beds_left}, "
            f"about {p.beds_left_min * scale:.0f} min in all"
        )
    for r in p.next[:NEXT_SHOWN]:
        at = f" at {point_text(r.point)}" if r.point else ""
        what = "next (the store holds it as running)" if r.running else "next to start"
        lines.append(f"  {what}: {r.phase} run of {r.condition}, seed {r.replicate}{at}")
    if len(p.next) > NEXT_SHOWN:
        lines.append(f"  and {len(p.next) - NEXT_SHOWN} more in the same batch")
    if p.resumable:
        at = ", ".join(f"{100 * s:.0f} %" for s in p.resumable)
        # a live campaign's running pass writes checkpoints too: its share is as done
        whose = "a killed attempt" if not any(r.running for r in p.next) else "a killed or running attempt"
        lines.append(
            f"  {len(p.resumable)} of them go on from a checkpoint of {whose} (at {at}): "
            f"about {p.resumed_min * scale:.0f} min less, taken off below"
        )
    if not p.runs_left:
        lines.append("  nothing is left to run")
        return "\n".join(lines)
    lo, hi = p.left_min
    both = f", about {_hours_span(lo / jobs, hi / jobs)} with {jobs} at a time" if jobs > 1 else ""
    early = "; a search that declares early uses less" if p.search_left else ""
    likely = p.left_at_next_min
    if likely is not None:
        where = (
            "every search and validation run at the next search point"
            if p.search_left
            else "every validation run at the chosen point"
        )
        lines.append(
            f"  all of it left, {where}: about {_hours_span(likely, likely)} of one core"
            + (f", {_hours_span(likely / jobs, likely / jobs)} with {jobs} at a time" if jobs > 1 else "")
        )
    lines.append(
        f"  all of it {'left ' if p.stored else ''}(at most): {_hours_span(lo, hi)} of one core{both}{early}"
    )
    if walltime_min is not None:
        lines += walltime_lines(p, jobs, walltime_min, deadline)
    return "\n".join(lines)
