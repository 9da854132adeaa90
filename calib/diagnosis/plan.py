"""What a diagnosis would cost before it runs (``calib diagnose --dry-run``).

A diagnosis is three tables of simulations and a re-calibration (:mod:`calib.diagnosis`):
the baseline at every recorded condition, always; the signature runs, only when the
baseline misses the recordings; the re-calibration and its check at every condition,
only when a deck effect is named. Each is a derived campaign, priced the way ``calib run
--dry-run`` prices a campaign (:func:`calib.plan.campaign_plan`): less the runs its
folder (or its mirror) already holds, with the beds still to pour. Which effect gets
named is known only once the signatures have run, so the re-calibration of one named
effect is priced as the campaign each candidate would get, cheapest to dearest, and a
set of more effects (up to ``max_effects``) as the campaign of the dearest candidates
named together. Every step is scaled by one ratio: what the model's cached runs took
against their deck estimates, else the ratio a walltime assumes. No simulation runs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from calib.config import MEASURES_BY_TEST
from calib.diagnosis.catalogue import Candidate, base_value, for_case, probe_value, signature_probes
from calib.diagnosis.refit import refit_doe
from calib.diagnosis.settings import DiagnosisSettings
from calib.diagnosis.sims import DiagnosisMirror, Simulator, default_cache
from calib.doe import Doe
from calib.plan import campaign_plan, planned_folder
from calib.plan.estimate import CampaignPlan
from calib.simulation import preflight_doe
from calib.space import Target


@dataclass(frozen=True)
class StepCost:
    """One step of a diagnosis: ``runs`` simulations still to run (``cached`` more are
    found done), ``beds`` beds to pour, and minutes of one core for both, scaled:
    ``minutes`` the dearest case, ``low_minutes`` the cheapest (the same where the step
    has one form). ``note`` says what the range spans."""

    step: str
    when: str  # the condition under which the diagnosis takes this step
    runs: int
    cached: int
    beds: int
    minutes: float
    low_minutes: float | None = None
    note: str = ""
    alternative: bool = False  # another form of the step before it, not an addition


@dataclass(frozen=True)
class DiagnosisPlan:
    """The steps of a diagnosis of ``name`` and their costs (minutes of one core)."""

    name: str
    conditions: list[str]
    fitted: list[str]
    held_out: list[str]
    replicates: int
    cache: Path
    deck_candidates: list[str]
    steps: tuple[StepCost, ...]
    scale: float  # deck estimate -> wall time: the cached runs' median ratio, or the default
    scaled_by_cache: bool  # whether ``scale`` comes from runs in the cache

    @property
    def at_most_min(self) -> float:
        """Every step taken at its dearest; of a step and its other forms (the
        re-calibration of one named effect, of two, ...) the dearest."""
        total, group = 0.0, 0.0
        for s in self.steps:
            if s.alternative:
                group = max(group, s.minutes)
            else:
                total, group = total + group, s.minutes
        return total + group


def _left(plan: CampaignPlan, scale: float) -> tuple[float, float]:
    """(cheapest, dearest) minutes of what ``plan`` leaves to run, beds included, at
    ``scale`` (``CampaignPlan.left_min`` is at the plan's own)."""
    lo, hi = plan.left_min
    return lo / plan.applied_scale * scale, hi / plan.applied_scale * scale


def _table_cost(step: str, when: str, plan: CampaignPlan, scale: float) -> StepCost:
    # a run of a condition whose decks equal an earlier one's takes that run's result:
    # neither to run nor found in the cache
    cached = plan.design_runs - plan.design_left - plan.shared_left
    return StepCost(step, when, plan.design_left, cached, plan.beds_left, _left(plan, scale)[1])


def _placeholder_targets(doe: Doe, fitted: list[str]) -> list[Target]:
    """Targets for pricing a re-calibration: the campaign is priced by its budget and its
    decks, not by what it would fit to (the recordings' features, known after the
    signatures)."""
    measure = MEASURES_BY_TEST[doe.case.test][0]
    return [Target(f"{measure}@{c}", measure, c, 1.0, 1.0, 1) for c in fitted]


def _refit_plan(
    doe: Doe,
    cands: list[Candidate],
    fitted: list[str],
    settings: DiagnosisSettings,
    folder: Path,
    mirror: Path | None,
) -> CampaignPlan:
    """The plan of the re-calibration campaign of ``cands`` named together."""
    start = {c.param: base_value(doe.case, c) for c in cands}
    refit = refit_doe(doe, start, _placeholder_targets(doe, fitted), fitted, settings)
    return campaign_plan(refit, planned_folder(folder, mirror), mirror=mirror)


def _refit_steps(
    sim: Simulator,
    deck: list[Candidate],
    fitted: list[str],
    conds: list[str],
    settings: DiagnosisSettings,
    out: Path,
    scale: float,
) -> list[StepCost]:
    """The re-calibration of one named effect (each candidate's own campaign, cheapest
    to dearest), of sets of up to ``max_effects`` (the campaign of the dearest ones named
    together), and the re-calibrated model at every condition (each candidate's probe
    standing in for the point it would find)."""
    folder = Path(out) / "refit"
    kept = sim.mirror.campaign_for(folder) if sim.mirror else None
    plans = {c.effect: _refit_plan(sim.doe, [c], fitted, settings, folder, kept) for c in deck}
    cost = {e: _left(p, scale)[1] for e, p in plans.items()}
    cheap, dear = min(cost, key=cost.get), max(cost, key=cost.get)
    one = plans[dear]
    steps = [
        StepCost(
            "re-calibration of one named effect",
            "if a deck effect is named",
            one.runs_left,
            0,
            max(p.beds_left for p in plans.values()),
            cost[dear],
            cost[cheap],
            f"{cheap} the cheapest, {dear} the dearest" if cheap != dear else "",
        )
    ]
    by_cost = sorted(deck, key=lambda c: cost[c.effect], reverse=True)
    for k in range(2, min(settings.max_effects, len(deck)) + 1):
        # the k dearest named together: their own campaign, its box's dearest corner
        dearest = by_cost[:k]
        joint = _refit_plan(sim.doe, dearest, fitted, settings, folder, kept)
        lo, hi = _left(joint, scale)
        steps.append(
            StepCost(
                f"re-calibration of {k} named effects",
                "if a set is named",
                joint.runs_left,
                0,
                joint.beds_left,
                hi,
                lo,
                note=f"at most: the {k} dearest named together ({', '.join(c.effect for c in dearest)})",
                alternative=True,
            )
        )
    checks = [
        sim.table_doe(
            "refit-check", [{c.param: probe_value(sim.doe.case, c, settings.probe_fraction)}], conds
        )
        for c in deck
    ]
    cache = planned_folder(sim.dir, sim.cache_mirror)
    priced = [campaign_plan(d, cache, mirror=sim.cache_mirror, shared_folder=True) for d in checks]
    high = max(priced, key=lambda p: _left(p, scale)[1])
    steps.append(
        StepCost(
            "the re-calibrated model at every condition",
            "if a deck effect is named",
            high.design_left,
            0,
            max(p.beds_left for p in priced),
            _left(high, scale)[1],
            min(_left(p, scale)[1] for p in priced),
        )
    )
    return steps


def diagnosis_plan(
    doe: Doe,
    conditions: tuple[list[str], list[str], list[str]],
    out: Path,
    *,
    replicates: int = 2,
    candidates: list[str] | None = None,
    cache: Path | None = None,
    settings: DiagnosisSettings | None = None,
    mirror: DiagnosisMirror | None = None,
) -> DiagnosisPlan:
    """The cost of diagnosing ``doe`` over ``conditions`` (recorded, fitted, held out:
    :func:`calib.diagnosis.split_conditions`) into ``out``, as :class:`DiagnosisPlan`.
    Every deck the diagnosis needs is rendered first, as the diagnosis does (ConfigError
    if one does not). With ``mirror``, a folder without a store is priced from the
    mirror's (the diagnosis would resume from it), and beds it holds packed are not
    priced."""
    settings = settings or DiagnosisSettings()
    preflight_doe(doe)
    doe = replace(doe, preflighted=True)
    conds, fitted, held = conditions
    sim = Simulator(doe, cache or default_cache(), replicates, 1, mirror=mirror)
    folder = planned_folder(sim.dir, sim.cache_mirror)

    def priced(name: str, points: list[dict], at: list[str]) -> CampaignPlan:
        return campaign_plan(
            sim.table_doe(name, points, at), folder, mirror=sim.cache_mirror, shared_folder=True
        )

    base = priced("baseline", [{}], conds)
    scale = base.applied_scale
    steps = [_table_cost("baseline", "always", base, scale)]
    deck = [c for c in for_case(doe.case, candidates) if c.kind == "deck"]
    if deck:
        probes = [pt for _, _, pt in signature_probes(doe.case, deck, settings)]
        sig = priced("signatures", probes, fitted)
        steps.append(_table_cost("signatures", "if the baseline misses the recordings", sig, scale))
        steps += _refit_steps(sim, deck, fitted, conds, settings, out, scale)
    return DiagnosisPlan(
        doe.name,
        conds,
        fitted,
        held,
        replicates,
        sim.dir,
        [c.effect for c in deck],
        tuple(steps),
        scale,
        base.scale is not None,
    )


def format_diagnosis_plan(p: DiagnosisPlan, jobs: int) -> str:
    """The plan as ``calib diagnose --dry-run`` prints it."""
    held = f"; held out {', '.join(p.held_out)}" if p.held_out else ""
    lines = [
        f"plan of the diagnosis of {p.name}: no error found before LIGGGHTS; nothing was run",
        f"  conditions: fitted {', '.join(p.fitted)}{held}; {p.replicates} seeds each; cache {p.cache}",
    ]
    if p.scaled_by_cache:
        lines.append(
            f"  times are deck estimates scaled by what the cached runs took (median {p.scale:.1f} times)"
        )
    else:
        lines.append(
            f"  no cached run to scale by yet: times are deck estimates x {p.scale:g}, what a walltime assumes"
        )
    for s in p.steps:
        cached = f" ({s.cached} more found done)" if s.cached else ""
        beds = f" and up to {s.beds} bed(s)" if s.beds else ""
        span = _hours(s.minutes)
        if s.low_minutes is not None and _hours(s.low_minutes) != span:
            span = f"{_hours(s.low_minutes)} to {span}"
        note = f" ({s.note})" if s.note else ""
        step = f"or {s.step}" if s.alternative else s.step
        lines.append(f"  {step} ({s.when}): {s.runs} simulations{cached}{beds}, {span}{note}")
    if p.deck_candidates:
        lines.append(
            f"  deck candidates probed ({len(p.deck_candidates)}): {', '.join(p.deck_candidates)}; "
            "--candidates takes fewer, the signatures' cost with them"
        )
    total = p.at_most_min
    both = f", about {_hours(total / jobs)} with {jobs} at a time" if jobs > 1 else ""
    lines.append(f"  at most about {_hours(total)} of one core{both}")
    return "\n".join(lines)


def _hours(minutes: float) -> str:
    return f"{minutes:.0f} min" if minutes < 90 else f"{minutes / 60:.1f} h"
