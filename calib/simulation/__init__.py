"""One simulation of a case, end to end: render -> run LIGGGHTS -> parse -> measure.

:func:`simulate` is what ``calib simulate`` calls and what a campaign calls per run.
Bin tests run in two stages: a *bed* (pour and settle, ``bed.restart``; :mod:`calib.beds`)
that is made once and reused by every pass whose bed inputs are equal, then the *pass* of
the tool.

Results are a flat dict of measures with units in the key names (``angle_deg``,
``draught_N``...), written to ``result.json``; a tool pass also writes ``force.csv``
with ``t_s,x_m,Fx_N,Fy_N,Fz_N`` (x_m = travel since the pass started, Fx_N the
draught, positive against the travel; Fz_N the soil's force on the tool, +z up).
"""

from __future__ import annotations

import hashlib
import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

from calib.beds import BED_RESTART, Progress, prepare_bed
from calib.checkpoint import CheckpointSettings
from calib.config import Case, estimated_bed_height_m, keys_of, resolve_name, unread_reason
from calib.config.located import key_line
from calib.contact_law import timestep_caution, timestep_problem, timestep_s, wall_step_problem
from calib.decks import (
    MAX_VTK_FRAMES,
    TIMEOUT_FACTOR,
    Deck,
    aor_deck,
    estimated_s,
    fill_deck,
    pass_deck,
    vtk_frames,
)
from calib.errors import CalibError, ConfigError
from calib.runner import check_ranks
from calib.simulation.aor import simulate_aor
from calib.simulation.bin import read_trace, simulate_bin, steady_window
from calib.simulation.output import SimResult, write_result
from calib.space import point_text

if TYPE_CHECKING:
    from calib.doe import Doe
    from calib.space import Parameter


def render_case(case: Case, out_dir: Path, bed_surface_m: float | None = None) -> list[Path]:
    """Write the decks and meshes of a case without running (``calib render``)."""
    out_dir = Path(out_dir)
    if case.test == "angle_of_repose":
        return [aor_deck(case).write(out_dir)]
    fill = fill_deck(case).write(out_dir / "bed")
    surface = bed_surface_m if bed_surface_m is not None else _guess_surface(case)
    passd = pass_deck(case, out_dir / "bed" / BED_RESTART, surface).write(out_dir / "pass")
    return [fill, passd]


def render_summary(case: Case) -> list[str]:
    """What a user wants to know before starting a run: time step, steps, particles, the
    estimated bed height (bins) and an estimated wall time on one core."""
    lines = []
    for label, d in case_decks(case):
        m = d.meta
        est = estimated_s(d)
        lines.append(
            f"{label}: dt {m['dt_s']:.3g} s, {m['steps']} steps, {m['particles']} particles, "
            f"about {est / 60:.1f} min on one core"
        )
    if case.test != "angle_of_repose":
        bed = _guess_surface(case)
        lines.append(
            f"estimated bed height {bed:.3f} m (tool bottom at {bed - case['tool']['depth_m']:.3f} m)"
        )
    return lines


def _guess_surface(case: Case) -> float:
    """Bed height estimate (m) before the bed exists (config.estimated_bed_height_m)."""
    return estimated_bed_height_m(case.data)


def simulate(
    case: Case,
    out_dir: Path,
    np_ranks: int | None = None,
    beds_dir: Path | None = None,
    bed_case: Case | None = None,
    progress: Progress | None = None,
    checkpoints: CheckpointSettings | None = None,
    warn: bool = True,
) -> SimResult:
    """Run ``case`` in ``out_dir`` and measure it. Writes result.json (and force.csv).

    ``bed_case`` is the case whose bed a tool pass starts from (default: ``case``):
    a campaign passes its base case so that every trial shares one bed, re-settled
    for ``bin.resettle_s`` with the trial's own parameters. A long tool pass writes
    checkpoints, and a pass killed in ``out_dir`` earlier goes on from its last one
    (:mod:`calib.checkpoint`; ``checkpoints`` says when). ``warn``: say what the case
    may get wrong (a time step above the automatic one); a campaign says it once, in
    :func:`preflight_doe`, not at every run.
    """
    preflight(case)  # a missing or broken STL fails here, before any LIGGGHTS starts
    if warn and (caution := timestep_caution(case)):
        warnings.warn(caution, stacklevel=2)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    np_ranks = np_ranks or case["run"]["np"]
    check_ranks(np_ranks)
    if case.test == "angle_of_repose":
        result = simulate_aor(case, out_dir, np_ranks, progress)
    else:
        result = simulate_bin(
            case, out_dir, np_ranks, beds_dir or out_dir / "beds", bed_case or case, progress, checkpoints
        )
    write_result(result, out_dir)
    return result


def case_decks(case: Case) -> list[tuple[str, Deck]]:
    """(label, deck) of every deck ``case`` renders, before any run: a bin's pass deck
    takes the estimated bed height (the real one follows from the fill deck)."""
    if case.test == "angle_of_repose":
        return [("angle of repose", aor_deck(case))]
    return [
        ("bed fill", fill_deck(case)),
        ("tool pass", pass_deck(case, Path(BED_RESTART), _guess_surface(case))),
    ]


#: a timeout set under this many times a deck's estimate is refused before any run
#: (measured passes have taken 1.5-2.3 times the estimate)
TIMEOUT_MARGIN = 2.0


def relative_cost(case: Case) -> float:
    """What a run's wall time scales with from one point of a condition to another (1/s):
    its particles over its time step, LIGGGHTS's cost being particles x steps. A stiffer
    unloading spring (ucgul2020's low restitution) shortens the step and raises it."""
    return case["particles"]["count"] / timestep_s(case)


def preflight(case: Case) -> str:
    """Checks that need no LIGGGHTS: the tool mesh loads and fits the box at both ends of
    its travel (with the bed height estimated), a timeout set below a deck's estimate
    would kill it, an explicit time step too large for its contacts, and ParaView frames
    so dense that no one could open them (:data:`MAX_VTK_FRAMES`). Raises
    ConfigError / TemplateError. Returns the decks' digest (:func:`input_digest`), from the
    same rendering."""
    if problem := timestep_problem(case):
        raise case.error(problem, "run.timestep_s")
    if problem := wall_step_problem(case):
        raise case.error(*problem)
    limit = case["run"]["timeout_s"]
    decks = case_decks(case)
    for label, deck in decks:
        if (frames := vtk_frames(deck, case)) > MAX_VTK_FRAMES:
            # the deck's simulated time over the most frames, rounded up to 2 digits
            least = deck.meta["steps"] * deck.meta["dt_s"] / MAX_VTK_FRAMES
            least = math.ceil(least / 10 ** (e := math.floor(math.log10(least)) - 1)) * 10**e
            raise case.error(
                f"run.vtk_every_s {case['run']['vtk_every_s']:g} s writes {frames} ParaView frames of "
                f"{deck.meta['particles']} particles in the {label} deck (at most {MAX_VTK_FRAMES}): "
                f"set it to at least {least:.2g} s",
                "run.vtk_every_s",
            )
        est = estimated_s(deck) / case["run"]["np"]  # as if the ranks shared it perfectly
        if limit != "auto" and float(limit) < TIMEOUT_MARGIN * est:
            raise case.error(
                f"run.timeout_s is {float(limit):.0f} s, but the {label} deck ({deck.meta['steps']} steps "
                f"of {deck.meta['particles']} particles) is estimated at {est:.0f} s on {case['run']['np']} core(s), and "
                f"measured runs take up to twice that: LIGGGHTS may be killed before it ends. Set "
                f"run.timeout_s to auto ({TIMEOUT_FACTOR:g}x the estimate) or to at least {TIMEOUT_MARGIN * est:.0f} s",
                "run.timeout_s",
            )
    return _digest(decks)


def preflight_doe(doe: Doe) -> None:
    """A doe's checks that need the decks, before any simulation: one case per
    condition renders (its meshes load and fit the box), at every end of every
    parameter's range (the others at their midpoint). Raises ConfigError naming the
    doe.yaml, the condition or the parameter and its line."""
    _check_searched_keys_read(doe)
    mid = {p.name: p.from_unit(0.5) for p in doe.parameters}
    cname = ""
    by_condition: dict[str, str] = {}
    try:
        for cname in doe.all_conditions():
            by_condition[cname] = preflight(doe.case_for(cname, mid, 1))
        if caution := timestep_caution(doe.case_for(cname, mid, 1)):
            warnings.warn(f"{doe.source}: {caution} (at the middle of the searched ranges)", stacklevel=2)
    except CalibError as exc:
        raise _midpoint_error(doe, cname, mid, exc) from None
    _check_conditions_differ(doe, by_condition)
    _check_table_rows(doe, mid)
    for p in doe.parameters:
        digests: dict[str, set[str]] = {c: set() for c in doe.all_conditions()}
        for value in p.levels if p.discrete else list(p.bounds):
            try:
                for cname in doe.all_conditions():
                    digests[cname].add(preflight(doe.case_for(cname, {**mid, p.name: value}, 1)))
            except CalibError as exc:
                what = _unplaced(exc)
                raise ConfigError(
                    f"at {p.name} = {value!r} (an end of its range): {what}",
                    doe.source,
                    doe.parameter_lines.get(p.name),
                    f"parameters.{p.name}",
                ) from None
        _check_changes_decks(doe, p, digests)


def _unplaced(exc: CalibError) -> str:
    """An error's text without its file and key, to be placed again at the doe's line."""
    return exc.message if isinstance(exc, ConfigError) else str(exc)


def _check_searched_keys_read(doe: Doe) -> None:
    """A searched parameter whose every key belongs to another contact law or tool kind
    in every condition (Y under Rocky's law) is read by no deck: refused as a search over
    nothing, before its values are tried on the case (where they would be refused as a
    key the case does not read, which says less about the search)."""
    try:
        cases = [doe.case_for(c, {}, 1).data for c in doe.all_conditions()]
    except CalibError:  # a condition that fails its checks: the midpoint's check names it
        return
    for p in doe.parameters:
        keys = sorted(keys_of(p.name))
        why = [unread_reason(d, k) for d in cases for k in keys]
        if why and all(why):
            raise ConfigError(
                f"{p.name} ({', '.join(keys)}) renders the same LIGGGHTS decks at every value of its "
                f"range in every condition: {why[0]}, so the search would fit noise; search a key "
                "this case reads, or change its law or tool",
                doe.source,
                doe.parameter_lines.get(p.name),
                f"parameters.{p.name}",
            )


def _midpoint_error(doe: Doe, cname: str, mid: dict[str, Any], exc: CalibError) -> ConfigError:
    """Condition ``cname`` failed its checks with every parameter at the middle of its
    range (``mid``): blamed on the searched ranges where the condition passes at the
    case's own values, else on the condition."""
    what = _unplaced(exc)
    if mid and not _fails(doe, cname, {}):
        # the condition is fine, the ranges' middle is not: which range, alone?
        names = [n for n in mid if _fails(doe, cname, {n: mid[n]})] or list(mid)
        one = len(names) == 1
        s = "" if one else "s"
        return ConfigError(
            f"at the middle of the searched range{s} ({point_text({n: mid[n] for n in names})}), "
            f"condition '{cname}': {what}; narrow the range{s}",
            doe.source,
            doe.parameter_lines.get(names[0]) if one else None,
            f"parameters.{names[0]}" if one else "parameters",
        )
    key = f"conditions.{cname}" if cname in doe.conditions else f"validation.conditions.{cname}"
    return ConfigError(f"condition '{cname}': {exc}", doe.source, key_line(doe.source, key), key)


def _check_table_rows(doe: Doe, checked: dict[str, Any]) -> None:
    """A table design's rows are the points it runs: each one renders in every condition
    (a row equal to ``checked``, the point already checked, is skipped). A row that fails
    is named at its own doe.yaml line (the key that fails, where the row sets it), not at
    the case file, which does not hold the row's value."""
    if doe.design.get("kind") != "table":
        return
    rows = doe.design.get("table") or []
    for i, row in enumerate(rows):
        if dict(row) == checked:
            continue
        cname = ""
        try:
            for cname in doe.all_conditions():
                preflight(doe.case_for(cname, dict(row), 1))
        except CalibError as exc:
            what = _unplaced(exc)
            bad = getattr(exc, "key", None)
            mine = [k for k in row if bad and (bad == k or bad in keys_of(k))]
            key = f"design.table[{i}]" + (f".{mine[0]}" if mine else "")
            lines = getattr(row, "lines", {})
            line = lines.get(mine[0]) if mine else getattr(row, "line", None)
            raise ConfigError(
                f"this row ({point_text(dict(row)) or 'the case as it is'}), condition '{cname}': {what}",
                doe.source,
                line or getattr(rows, "line", None),
                key,
            ) from None


def _fails(doe: Doe, cname: str, params: dict[str, Any]) -> bool:
    """Whether condition ``cname`` at ``params`` (the rest at the case's values) fails
    its checks."""
    try:
        preflight(doe.case_for(cname, params, 1))
    except CalibError:
        return True
    return False


# case keys that decide what is read from a run, or where its tool sits on the real bed,
# not what the rendered decks hold: the digest renders on an estimated bed, so neither the
# steady window (where a pass takes its tool's depth from) nor ``tool.depth_from`` shows
# there. Conditions apart in such keys are not twins
_NOT_IN_DECKS = ("measure.", "run.timeout_s", "tool.depth_from")


def _check_changes_decks(doe: Doe, p: Parameter, digests: dict[str, set[str]]) -> None:
    """A searched parameter whose every value renders the same decks in every condition
    (Y under a law without a yield strength, a tool depth in a pile test) changes
    nothing: the search would fit noise. ``digests``: condition -> the input digests of
    the parameter's ends there."""
    if len(p.levels if p.discrete else p.bounds) < 2 or any(len(d) > 1 for d in digests.values()):
        return
    keys = keys_of(p.name)
    if all(k.startswith(_NOT_IN_DECKS) for k in keys):
        return
    raise ConfigError(
        f"{p.name} ({', '.join(sorted(keys))}) renders the same LIGGGHTS decks at every value of its "
        f"range in every condition, so the search would fit noise; check that this case's "
        f"{doe.case.test} test and contact law use it, or remove it from the parameters",
        doe.source,
        doe.parameter_lines.get(p.name),
        f"parameters.{p.name}",
    )


def _twin_pairs(doe: Doe, digests: dict[str, str]) -> list[tuple[str, str, list[str]]]:
    """(earlier condition, later condition, the keys they set differently) for each later
    condition whose decks equal an earlier one's and whose differences are all keys that
    reach neither the decks nor the reading of the run (a wing number for a box tool): on
    one seed the two are one simulation. ``digests``: condition -> its decks' digest."""
    conds = doe.all_conditions()
    first: dict[str, str] = {}
    out = []
    for name, digest in digests.items():
        other = first.setdefault(digest, name)
        if other == name:
            continue
        a, b = conds[other], conds[name]
        keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        if not keys or any(resolve_name(k).startswith(_NOT_IN_DECKS) for k in keys):
            # one case (one run key), or what is read from the run or where its tool sits
            # on the real bed differs: not one simulation
            continue
        out.append((other, name, keys))
    return out


def deck_twins(doe: Doe) -> dict[str, str]:
    """Condition -> the earlier condition it is one simulation with on every seed (the
    same decks at the middle of the searched ranges, the differences in keys nothing
    reads; :func:`_twin_pairs`). A campaign runs the earlier one and gives its result to
    both. Empty where a condition's decks do not render (preflight says why)."""
    mid = {p.name: p.from_unit(0.5) for p in doe.parameters}
    try:
        digests = {c: input_digest(doe.case_for(c, mid, 1)) for c in doe.all_conditions()}
    except CalibError:
        return {}
    return {name: other for other, name, _ in _twin_pairs(doe, digests)}


def _check_conditions_differ(doe: Doe, digests: dict[str, str]) -> None:
    """Two conditions whose overrides differ in keys that the decks never hold (a wing
    number for a box tool) are one simulation on one seed. A search that fits them to
    their two targets would fit one number to both: refused. Where nothing is fitted (a
    table of predictions, such as katinas2025's O1 and O2, which calib builds as one
    mesh) it is said, not refused: the campaign runs one simulation for both
    (:func:`deck_twins`). ``digests``: condition -> its decks' digest."""
    conds = doe.all_conditions()
    for other, name, keys in _twin_pairs(doe, digests):
        a, b = conds[other], conds[name]
        set_ = "; ".join(f"{k}: {a.get(k, '(unset)')} / {b.get(k, '(unset)')}" for k in keys)
        what = (
            f"conditions '{other}' and '{name}' render the same LIGGGHTS decks: what they set "
            f"differently ({set_ or 'nothing'}) makes no difference to this {doe.case.test} case's decks"
        )
        if doe.optimiser.get("kind") != "none":
            raise ConfigError(
                f"{what}, so the search would fit one simulation to both conditions' targets: give "
                f"them overrides the tool or the test uses, or merge them",
                doe.source,
                None,
                f"conditions.{name}",
            )
        warnings.warn(f"{doe.source}: {what}; on one seed they are one simulation, run once", stacklevel=3)


def input_digest(case: Case) -> str:
    """sha256 of every deck and mesh that ``case`` renders (:func:`case_decks`)."""
    return _digest(case_decks(case))


def _digest(decks: list[tuple[str, Deck]]) -> str:
    h = hashlib.sha256()
    for _, d in decks:
        h.update(d.digest().encode())
    return h.hexdigest()


__all__ = [
    "simulate",
    "render_case",
    "render_summary",
    "case_decks",
    "prepare_bed",
    "preflight",
    "preflight_doe",
    "relative_cost",
    "input_digest",
    "deck_twins",
    "read_trace",
    "steady_window",
    "write_result",
    "SimResult",
]
