"""Case files: YAML with line numbers, a schema language, and the case schema.

A *case* describes one lab test to simulate: the test, particles, material and
interaction parameters, geometry, run control and the measure to take. It is a plain
YAML file (see ``docs/cases.md``); :func:`load_case` validates it and fills defaults,
and :func:`apply_overrides` applies ``--set NAME=VALUE`` changes.

Every error names the file, the line and the dotted key path, so a user can go straight
to the typo. The same machinery validates doe.yaml (:mod:`calib.doe`).

- :mod:`.located`: YAML loading that remembers lines;
- :mod:`.schema`: fields, checks and :func:`validate`;
- :mod:`.case_schema`: the tests, their measures and the case schema;
- :mod:`.names`: aliases, group aliases and derived names, and what each stands for;
- :mod:`.case`: :class:`Case`, loading and ``--set`` overrides;
- :mod:`.checks`: checks across keys (geometry, settings that need each other).
"""

from calib.config.case import Case, apply_overrides, case_from_dict, load_case, parse_value
from calib.config.case_schema import CASE_SCHEMA, MEASURES_BY_TEST, TESTS, measure_problem
from calib.config.checks import (
    BED_PACKING,
    POUR_PACKING,
    estimated_bed_height_m,
    largest_radius_m,
    mean_particle_volume_m3,
    unread_reason,
)
from calib.config.located import OFF, Located, LocatedList, load_yaml
from calib.config.names import (
    ALIASES,
    GROUP_ALIASES,
    case_paths,
    expand,
    keys_of,
    parameter_names,
    resolve_name,
    value_problem,
)
from calib.config.schema import (
    MAX_PARTICLES,
    MAX_REPLICATE,
    F,
    at_least,
    between,
    fraction,
    nonneg,
    plain_name,
    plainly,
    positive,
    travel_window,
    validate,
)

__all__ = [
    "ALIASES",
    "BED_PACKING",
    "CASE_SCHEMA",
    "GROUP_ALIASES",
    "MAX_PARTICLES",
    "MAX_REPLICATE",
    "MEASURES_BY_TEST",
    "measure_problem",
    "OFF",
    "POUR_PACKING",
    "TESTS",
    "Case",
    "F",
    "Located",
    "LocatedList",
    "apply_overrides",
    "at_least",
    "between",
    "case_from_dict",
    "estimated_bed_height_m",
    "case_paths",
    "expand",
    "keys_of",
    "fraction",
    "largest_radius_m",
    "load_case",
    "load_yaml",
    "mean_particle_volume_m3",
    "unread_reason",
    "nonneg",
    "parameter_names",
    "parse_value",
    "plain_name",
    "plainly",
    "positive",
    "resolve_name",
    "travel_window",
    "validate",
    "value_problem",
]
