"""The loaded campaign: :class:`Doe`, what a calibration campaign is made of."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from calib.config import (
    MEASURES_BY_TEST,
    Case,
    apply_overrides,
    expand,
    resolve_name,
    validate,
)
from calib.doe.schema import DOE_SCHEMA, check_case_path
from calib.errors import ConfigError
from calib.space import Parameter, Target

# case keys that change the particles of a bed (a restart fixes them)
# a settled bed fixes these: its particles, its bin, and its atom types (a floor of its
# own is a fourth type, and its friction shapes the pour)
BED_LEVEL = ("particles.radius_m", "particles.radius_spread", "particles.count", "bin.", "sand_floor.")


@dataclass
class Doe:
    source: Path
    name: str
    case: Case
    parameters: list[Parameter]
    conditions: dict[str, dict[str, Any]]
    targets: list[Target]
    design: dict[str, Any]
    optimiser: dict[str, Any]
    budget: int
    tolerance: float
    jobs: int
    np: int
    validation_conditions: dict[str, dict[str, Any]] = field(default_factory=dict)
    validation_targets: list[Target] = field(default_factory=list)
    validation_replicates: int = 3
    diagnosis: dict[str, Any] = field(default_factory=dict)  # DiagnosisSettings overrides
    # doe.yaml lines of the settings sections and their keys: "diagnosis", "diagnosis.NAME",
    # "optimiser.settings", "optimiser.settings.NAME"
    setting_lines: dict[str, int] = field(default_factory=dict)
    parameter_lines: dict[str, int | None] = field(default_factory=dict)  # doe.yaml line of each
    preflighted: bool = False  # its decks were checked (simulation.preflight_doe); subsets inherit it
    budget_given: bool = False  # the budget came from --budget, not from the doe.yaml

    def setting_line(self, section: str, name: str | None) -> int | None:
        """The doe.yaml line of setting ``name`` in ``section`` ("diagnosis" or
        "optimiser.settings"), else of the section itself."""
        return self.setting_lines.get(f"{section}.{name}") or self.setting_lines.get(section)

    def validation_runs(self) -> int:
        """How many runs the validation makes at the chosen point: every condition, fitted
        and held out, at each of ``validation_replicates`` fresh seeds; 0 without one."""
        if not (self.validation_conditions or self.validation_targets):
            return 0
        return (len(self.conditions) + len(self.validation_conditions)) * self.validation_replicates

    def case_for(self, condition: str, params: dict[str, Any], replicate: int) -> Case:
        """The case of one run: base case + condition + parameters + replicate seed."""
        values = {**self.all_conditions()[condition], **params, "particles.seed": replicate}
        return apply_overrides(self.case, values)

    def bed_case_for(self, condition: str, replicate: int, params: dict[str, Any] | None = None) -> Case:
        """The case whose bed a run starts from: pass-level parameters (E, friction,
        density...) are left at the base values, so all trials of a condition and
        replicate share one settled bed; bed-level ones (particle size and count, PSD,
        bin) make their own bed, since a restart fixes the particles."""
        bed_level = {k: v for k, v in expand(params or {}).items() if resolve_name(k).startswith(BED_LEVEL)}
        return apply_overrides(
            self.case, {**self.all_conditions()[condition], **bed_level, "particles.seed": replicate}
        )

    def search_beds(self) -> int:
        """How many settled beds the search runs share: a bin test's runs at one seed
        start from one bed (:meth:`bed_case_for`), so one per search replicate; 0 for a
        pile (each run pours its own), or when a searched parameter is bed-level (each
        point makes its own bed)."""
        if self.case.test == "angle_of_repose":
            return 0
        for p in self.parameters:
            if any(resolve_name(k).startswith(BED_LEVEL) for k in expand({p.name: p.from_unit(0.5)})):
                return 0
        return int(self.optimiser["replicates"])

    def all_conditions(self) -> dict[str, dict[str, Any]]:
        return {**self.conditions, **self.validation_conditions}

    def subset(
        self,
        name: str,
        conditions: list[str],
        *,
        parameters: list[Parameter] | None = None,
        targets: list[Target] | None = None,
        design: dict[str, Any] | None = None,
        optimiser: dict[str, Any] | None = None,
        budget: int | None = None,
    ) -> Doe:
        """A derived campaign on this doe's case, such as a diagnosis's signature runs or
        its re-calibration.

        ``conditions`` are chosen among this doe's (fitting or validation) conditions;
        ``parameters`` must name case keys; ``targets`` must sit on those conditions and
        be measures of the case's test. ``design`` and ``optimiser`` are validated and
        completed with defaults exactly as a doe.yaml's sections are. The budget
        defaults to one run per table point, condition and replicate. Raises
        ConfigError naming the first thing that is wrong."""
        known = self.all_conditions()
        unknown = [c for c in conditions if c not in known]
        if unknown or not conditions:
            raise ConfigError(f"{name}: unknown or no conditions {unknown}; defined: {', '.join(known)}")
        parameters = list(parameters or [])
        for p in parameters:
            check_case_path(p.name, self.source, {}, f"{name}.parameters.{p.name}", None)
        targets = list(targets or [])
        for t in targets:
            if t.condition not in conditions or t.measure not in MEASURES_BY_TEST[self.case.test]:
                raise ConfigError(
                    f"{name}: target {t.name} ({t.measure} at {t.condition}) is not a measure of a "
                    f"{self.case.test} test on one of the conditions {', '.join(conditions)}"
                )
        sections = validate(
            {"design": design or {"kind": "none"}, "optimiser": optimiser or {"kind": "none"}},
            {"design": DOE_SCHEMA["design"], "optimiser": DOE_SCHEMA["optimiser"]},
            self.source,
            f"{name}.",
        )
        opt = sections["optimiser"]
        if opt["kind"] != "none" and not targets:
            raise ConfigError(f"{name}: an optimiser needs at least one target")
        rows = len(sections["design"]["table"] or []) or 1
        return replace(
            self,
            name=name,
            parameters=parameters,
            conditions={c: known[c] for c in conditions},
            targets=targets,
            design=sections["design"],
            optimiser=opt,
            budget=budget or rows * len(conditions) * opt["replicates"],
            validation_conditions={},
            validation_targets=[],
        )
