"""What a diagnosis checks and splits before it simulates anything: the seeds, the
candidate names, the ``diagnosis:`` settings, the recordings and which recorded
conditions are fitted or held out. Pure functions of the doe and the recordings."""

from __future__ import annotations

from dataclasses import fields, replace
from pathlib import Path

from calib.diagnosis.catalogue import CATALOGUE
from calib.diagnosis.recordings import Recordings, load_recordings
from calib.diagnosis.settings import DiagnosisSettings
from calib.doe import Doe
from calib.doe.schema import seeds_problem
from calib.errors import CalibError, ConfigError, with_article
from calib.space import MAX_REPLICATES

__all__ = ["calibration_doe", "check_inputs", "diagnosis_settings", "split_conditions"]


def split_conditions(
    doe: Doe, recordings: Recordings, held_out: list[str] | None
) -> tuple[list[str], list[str], list[str]]:
    """(recorded, fitted, held-out) condition names in the doe's order. ``held_out`` None:
    the last of three or more recorded conditions is held out."""
    order = list(doe.all_conditions())
    conds = sorted(recordings.conditions, key=order.index)  # the doe's order
    if held_out is None:
        held = [conds[-1]] if len(conds) >= 3 else []
    else:
        held = list(held_out)
        unknown = [c for c in held if c not in conds]
        if unknown:
            raise CalibError(
                f"--held-out {', '.join(unknown)}: not among the recorded conditions ({', '.join(conds)})"
            )
    fitted = [c for c in conds if c not in held]
    if not fitted:
        raise CalibError("every recorded condition is held out: keep at least one to fit")
    return conds, fitted, held


def calibration_doe(doe: Doe, recordings: Recordings, held_out: list[str] | None) -> Doe:
    """``doe`` for the calibration a diagnosis starts from (``--calibrate``), without its
    held-out conditions and their targets: what a diagnosis scores as held out must not
    have been fitted first. Refused when no target is left."""
    _, _, held = split_conditions(doe, recordings, held_out)
    if not held:
        return doe
    targets = [t for t in doe.targets if t.condition not in held]
    if not targets:
        raise CalibError(
            f"every calibration target of {doe.name} sits at a held-out condition ({', '.join(held)}): "
            "hold out another with --held-out, or calibrate first with calib run"
        )
    return replace(
        doe, conditions={c: v for c, v in doe.conditions.items() if c not in held}, targets=targets
    )


def diagnosis_settings(doe: Doe) -> DiagnosisSettings:
    """The doe's ``diagnosis:`` settings; a ConfigError naming the file, line and key for
    an unknown or ill-typed one. ``calib run`` checks them too, so a typo is found before
    a campaign's hours, not when a diagnosis starts from it."""
    try:
        return DiagnosisSettings.from_mapping(doe.diagnosis)
    except (KeyError, TypeError) as exc:
        known = ", ".join(f.name for f in fields(DiagnosisSettings))
        what = (
            f"unknown diagnosis setting(s) {exc}; known: {known}"
            if isinstance(exc, KeyError)
            else f"diagnosis setting {exc}"
        )
        name = getattr(exc, "setting", None)
        raise ConfigError(
            what,
            doe.source,
            doe.setting_line("diagnosis", name),
            f"diagnosis.{name}" if name else "diagnosis",
        ) from None


def check_inputs(
    doe: Doe,
    recordings: str | Path,
    *,
    replicates: int = 2,
    held_out: list[str] | None = None,
    candidates: list[str] | None = None,
    settings: DiagnosisSettings | None = None,
) -> tuple[DiagnosisSettings, Recordings]:
    """Everything a diagnosis can refuse before any simulation: the seeds, the candidate
    names, the doe's ``diagnosis:`` settings, the recordings file and the held-out names.
    Returns the settings and the recordings read."""
    # A scatter needs two seeds; the upper bound is the doe's (its seed ranges must not overlap).
    if replicates < 2 or seeds_problem(replicates):
        raise CalibError(
            f"--replicates {replicates}: must be 2-{MAX_REPLICATES - 1} "
            "(a scatter needs at least 2 seeds per condition, and the seed ranges of "
            "search and verification must not overlap)"
        )
    unknown = [c for c in candidates or [] if c not in CATALOGUE]
    if unknown:
        raise CalibError(f"unknown candidate(s) {', '.join(unknown)}; the catalogue: {', '.join(CATALOGUE)}")
    test = doe.case.test
    if foreign := [c for c in candidates or [] if test not in CATALOGUE[c].tests]:
        # for_test would drop them silently, and a diagnosis of them all would probe nothing
        theirs = "; ".join(f"{c} is for {' and '.join(CATALOGUE[c].tests)} tests" for c in foreign)
        mine = [n for n, c in CATALOGUE.items() if test in c.tests]
        raise CalibError(
            f"--candidates: {theirs}, and this doe's case is {with_article(test)} test; for it: {', '.join(mine)}"
        )
    if settings is None:
        settings = diagnosis_settings(doe)
    rec = load_recordings(recordings, doe)
    split_conditions(doe, rec, held_out)
    return settings, rec
