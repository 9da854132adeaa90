"""What a campaign checks before it runs anything, and what identifies its question."""

from __future__ import annotations

import hashlib
import json

from calib.doe import Doe
from calib.errors import ConfigError
from calib.optimisers import SurrogateSettings
from calib.simulation import preflight_doe
from calib.store import CampaignState, Store, run_key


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
    if doe.optimiser["kind"] == "surrogate":
        try:
            SurrogateSettings.from_mapping(doe.optimiser.get("settings"))
        except (KeyError, TypeError, ValueError) as exc:
            known = ", ".join(SurrogateSettings.__dataclass_fields__)
            raise ConfigError(
                f"optimiser settings: {exc} (known: {known})", doe.source, None, "optimiser.settings"
            ) from None
    if not doe.preflighted:
        preflight_doe(doe)
