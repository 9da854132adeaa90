"""What a campaign checks before it runs anything, and what identifies its question."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

from calib.beds import bed_deck
from calib.config import Case, keys_of, plainly
from calib.designs import MAX_DESIGN_POINTS, design_size
from calib.doe import Doe
from calib.errors import CalibError, ConfigError, with_article
from calib.identity import run_key, stated_case
from calib.optimisers import SurrogateSettings
from calib.simulation import preflight_doe
from calib.store import CampaignState, Store


def doe_digest(doe: Doe) -> str:
    """What decides a campaign's answer, hashed: its question (parameters, conditions,
    targets, validation, design, optimiser and its settings, budget, tolerance) and its
    engine (the base case's run key: decks, LIGGGHTS build, measures). Not the number of
    simulations at once, the executor, nor the doe's file or line numbers."""
    question = {
        "parameters": [
            (p.name, p.path, p.bounds, p.scale, p.levels, p.start, p.step) for p in doe.parameters
        ],
        "targets": [
            (t.name, t.measure, t.condition, t.mean, t.sd, t.n, t.weight, t.window_m, t.tolerance)
            for t in (*doe.targets, *doe.validation_targets)
        ],
        "conditions": doe.conditions,
        "validation": [doe.validation_conditions, doe.validation_replicates],
        "design": doe.design,
        "optimiser": doe.optimiser,
        "budget": doe.budget,
        "tolerance": doe.tolerance,
        "engine": run_key(doe.case),
    }
    return hashlib.sha256(json.dumps(question, sort_keys=True, default=str).encode()).hexdigest()[:20]


def is_concluded(store: Store, doe: Doe) -> bool:
    """Whether the campaign in ``store`` ran to its end with this very question and
    engine (:func:`doe_digest`): then nothing is left to run."""
    concluded = store.get_meta("concluded") or {}
    return store.state() is CampaignState.FINISHED and concluded.get("doe") == doe_digest(doe)


def is_answered(store: Store, doe: Doe) -> bool:
    """Whether the campaign in ``store`` searched this very question and engine to its
    answer (``answered``, :func:`doe_digest`): what is left, unless :func:`is_concluded`,
    is its validation at the stored point."""
    answered = store.get_meta("answered") or {}
    return answered.get("doe") == doe_digest(doe)


def check_campaign(doe: Doe) -> None:
    """The checks a campaign makes before its first simulation that need neither
    LIGGGHTS nor a store (``calib run`` and ``calib run --dry-run`` alike): it runs
    something, its optimiser's settings exist, and every deck it needs renders
    (:func:`calib.simulation.preflight_doe`). Raises ConfigError naming the doe and key."""
    if doe.design.get("kind") == "none" and doe.optimiser.get("kind") == "none":
        # a model for `calib diagnose`, not a campaign: say so rather than run nothing
        raise ConfigError(
            "design kind 'none' with optimiser kind 'none' runs no simulation; to run the "
            "case once per condition, write design: {kind: table, table: [{}]}",
            doe.source,
            None,
            "design.kind",
        )
    if doe.optimiser["kind"] != "surrogate" and doe.optimiser.get("settings"):
        # only the surrogate reads them: a misspelt or misplaced setting would do nothing
        raise ConfigError(
            f"optimiser settings ({', '.join(doe.optimiser['settings'])}) are the surrogate's; optimiser "
            f"kind {doe.optimiser['kind']} reads none: remove them, or use kind surrogate",
            doe.source,
            doe.setting_line("optimiser.settings", None),
            "optimiser.settings",
        )
    if doe.optimiser["kind"] == "surrogate":
        try:
            SurrogateSettings.from_mapping(doe.optimiser.get("settings"))
        except (KeyError, TypeError, ValueError) as exc:
            known = ", ".join(f.name for f in dataclasses.fields(SurrogateSettings))
            name = getattr(exc, "setting", None)
            what = f"unknown {exc.args[0]}" if isinstance(exc, KeyError) else str(exc)
            raise ConfigError(
                f"optimiser settings: {what} (known: {known})",
                doe.source,
                doe.setting_line("optimiser.settings", name),
                f"optimiser.settings.{name}" if name else "optimiser.settings",
            ) from None
    check_design_fits(doe)
    if not doe.preflighted:
        preflight_doe(doe)


def check_design_fits(doe: Doe) -> None:
    """A design the doe's own budget cannot run whole is refused: the campaign keeps its
    first points in their order, so the rest (a factorial's upper levels) would never
    run. A --budget below it is a deliberate cut (a smoke run) and stands. A design of
    more than MAX_DESIGN_POINTS is refused before it is enumerated (that would hang)."""
    d = doe.design
    size = design_size(d["kind"], doe.parameters, d["runs"], d["levels"], d["table"])
    what = f"design {d['kind']} has {size} points"
    if size > MAX_DESIGN_POINTS:
        raise ConfigError(
            f"{what}, more than {MAX_DESIGN_POINTS} (each one a simulation): lower design.levels "
            "or design.runs, or search with an optimiser",
            doe.source,
            None,
            "design",
        )
    per_point = len(doe.conditions) * doe.optimiser["replicates"]
    sims = size * per_point
    if not doe.budget_given and sims > doe.budget:
        raise ConfigError(
            f"{what}, {sims} simulations at {per_point} a point (conditions x replicates); a budget "
            f"of {doe.budget} runs only the first {doe.budget // per_point} of them and leaves the "
            f"rest unrun: raise budget to at least {sims}, or lower design.levels or design.runs",
            doe.source,
            doe.setting_line("budget", None),
            "budget",
        )


def check_same_campaign(
    stored_doe: dict[str, Any] | None,
    doe: Doe,
    folder: Path,
    remedy: str | None = None,
    stored_test: str | None = None,
) -> None:
    """A folder holds one campaign: a store another doe (by name) ran would get this
    one's runs mixed into its rows and its records overwritten. ``stored_doe``: the
    store's ``doe`` meta (None for a new store, or one older than that record).
    ``remedy``: what to do instead, where that is not to run elsewhere (``calib report``).
    ``stored_test``: the test its case ran (its ``case`` meta), where known: a store of
    another test is refused too (one without a ``doe`` record says no name)."""
    if stored_test and stored_test != doe.case.test:
        raise CalibError(
            f"{folder}: its campaign ran {stored_test} tests, and {doe.source} is "
            f"{with_article(doe.case.test)} doe: {remedy or 'give it a folder of its own (--out)'}"
        )
    old = (stored_doe or {}).get("name")
    if old and _plain(old) != _plain(doe.name):
        remedy = remedy or (
            f"give it a folder of its own (--out), or remove {folder} to start there anew; if it "
            f"is that campaign renamed, give its doe name: {_plain(old)}"
        )
        raise CalibError(
            f"{folder} holds the store of campaign {old!r} (run from {stored_doe.get('source')}); "
            f"{doe.source} is campaign {doe.name!r}: {remedy}"
        )


def changed_targets(stored: list[dict[str, Any]] | None, doe: Doe) -> list[str]:
    """The targets a store's campaign ran against (its ``targets`` meta) that ``doe``
    states otherwise, or not at all, as ``measure@condition: stored -> now`` (for a
    report rebuilt with an edited doe: it would judge the runs by the new numbers); []
    where they agree or the store kept none. Two targets on one measure and condition
    (other windows) are compared as a list, not merged."""
    if not stored:
        return []
    now = [(t.measure, t.condition, t.mean, t.sd) for t in (*doe.targets, *doe.validation_targets)]
    was = [(t.get("measure"), t.get("condition"), t.get("mean"), t.get("sd")) for t in stored]
    out = []
    for m, c, mean, sd in was:
        if (m, c, mean, sd) in now:
            continue
        same = [f"{x[2]:g} ± {x[3]:g}" for x in now if x[:2] == (m, c)]
        out.append(f"{m}@{c}: {mean:g} ± {sd:g} -> {' or '.join(same) or 'no target'}")
    return out


def _plain(name: str) -> str:
    """A name as names must now be spelt: a store named before that rule ('my sand')
    is the campaign its renamed doe ('my-sand') resumes."""
    return plainly(name)


def _flat(d: Any, prefix: str = "") -> dict[str, Any]:
    if not isinstance(d, dict):
        return {prefix[:-1]: d}
    out: dict[str, Any] = {}
    for k, v in d.items():
        out.update(_flat(v, f"{prefix}{k}."))
    return out


def _v(x: Any) -> str:
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def case_changes(stored_case: dict[str, Any] | None, case: dict[str, Any], limit: int = 6) -> list[str]:
    """What differs between the case a store's runs were made with (its ``case`` meta)
    and this doe's, key by key (``sand_sand.friction 0.629 -> 0.7``; at most ``limit``
    and a count of the rest). Empty when they agree or nothing is stored."""
    if not stored_case:
        return []
    # compared as a run key sees them (no labels, no defaults a newer calib added), shown
    # as the cases spell them
    old, new = _flat(stated_case(Case(stored_case))), _flat(stated_case(Case(case)))
    diff = [k for k in sorted(old.keys() | new.keys()) if old.get(k) != new.get(k)]
    old_all, new_all = _flat(stored_case), _flat(case)
    text = [f"{k} {_v(old_all.get(k, '(unset)'))} -> {_v(new_all.get(k, '(unset)'))}" for k in diff[:limit]]
    if len(diff) > limit:
        text.append(f"and {len(diff) - limit} more")
    return text


def check_bed_base(stored_case: dict[str, Any] | None, doe: Doe, folder: Path) -> None:
    """A bin test's beds are poured at the base case's values of the searched parameters
    (one bed per condition and seed, shared by every point: ``Doe.bed_case_for``), and a
    run's key holds its own values, not its bed's. So a base value of a searched key
    changed since the store's runs (``stored_case``: its ``case`` meta) would put new runs
    on other beds than the stored ones they are compared with, under the same keys.
    ConfigError naming the parameter when that changes the bed."""
    if not stored_case or doe.case.test == "angle_of_repose":
        return
    old_case = dataclasses.replace(doe.case, data=stored_case)
    old, new = _flat(stated_case(old_case)), _flat(stated_case(doe.case))
    for p in doe.parameters:
        searched = keys_of(p.name)
        moved = [
            k
            for k in sorted(old.keys() | new.keys())
            if old.get(k) != new.get(k) and any(k == s or k.startswith(s + ".") for s in searched)
        ]
        if moved:
            break
    else:
        return
    if _same_beds(doe, old_case):
        return
    was = ", ".join(f"{k} {_v(old.get(k, '(default)'))}" for k in moved)
    now = ", ".join(f"{_v(new.get(k, '(default)'))}" for k in moved)
    raise ConfigError(
        f"the base value of searched parameter {p.name} is {now} here, but the store in {folder} "
        f"ran with {was}: beds are poured at the base values (one per condition and seed, "
        "shared by every point), so new runs would stand on other beds than the stored runs "
        "they are compared with, under the same keys. Put the base value back (case.yaml, "
        "--set or --params-from), or run this doe into a new --out",
        doe.source,
        doe.parameter_lines.get(p.name),
        f"parameters.{p.name}",
    )


def _same_beds(doe: Doe, old_case: Case) -> bool:
    """Whether the doe's first condition pours the same bed (seed 1) from ``old_case`` as
    from its own case: a pass-level key (tool friction) is not in the fill deck."""
    cond = next(iter(doe.all_conditions()))
    try:
        before = bed_deck(dataclasses.replace(doe, case=old_case).bed_case_for(cond, 1))[0]
    except (CalibError, KeyError, TypeError, ValueError):  # a stored case this calib cannot render
        return True
    return before == bed_deck(doe.bed_case_for(cond, 1))[0]


def unreproduced_conditions(store: Store, doe: Doe) -> list[str]:
    """The conditions whose latest finished run in ``store`` this doe renders under another
    key (at the run's own point and seed), sorted: their finished runs will not be reused.
    One run per condition is rendered again, so a store of hundreds costs seconds at most.

    A changed case, template, mesh, contact law, LIGGGHTS build or measures version does
    this on purpose; on an unchanged case it means the decks render differently here (a
    machine whose floating point gave other bytes was seen: ``docs/runs.md``)."""
    conditions = doe.all_conditions()
    latest = {r.condition: r for r in store.records() if r.condition in conditions}
    unmatched = []
    for c, r in latest.items():
        try:
            key = run_key(doe.case_for(c, r.params, r.replicate))
        except (CalibError, KeyError, TypeError, ValueError):  # a point the doe no longer takes
            continue
        if key != r.key:
            unmatched.append(c)
    return sorted(unmatched)
