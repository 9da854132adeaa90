"""doe.yaml: one file that describes a calibration campaign.

It names the case, the parameters to search, the conditions to simulate, the measured
targets, the design, the optimiser, the budget and the parallelism. It is validated
completely on load: any problem raises :class:`calib.errors.ConfigError` with the
file, line and key path, before a single simulation starts. ``docs/doe.md`` and
``cases/smoke/doe_aor.yaml`` show every key.
"""

from __future__ import annotations

from calib.doe.load import load_doe
from calib.doe.model import BED_LEVEL, Doe
from calib.space import Parameter, Target, level_number

__all__ = ["BED_LEVEL", "Doe", "Parameter", "Target", "level_number", "load_doe"]
