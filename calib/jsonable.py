"""JSON and YAML for results (result.json, the store, diagnosis.json, best.yaml): numpy
values as plain ones."""

from __future__ import annotations

import math
from typing import Any


def json_default(o: Any) -> Any:
    """``json.dumps(default=...)`` for results: numpy arrays and scalars as plain values,
    anything else as its string."""
    if hasattr(o, "tolist"):
        return o.tolist()  # numpy arrays and numpy scalars alike
    return str(o)


def significant(o: Any, digits: int) -> Any:
    """Floats rounded to ``digits`` significant figures, anywhere in ``o``."""
    if isinstance(o, dict):
        return {k: significant(v, digits) for k, v in o.items()}
    if isinstance(o, list):
        return [significant(v, digits) for v in o]
    if isinstance(o, float) and math.isfinite(o) and o != 0:
        return float(f"{o:.{digits}g}")
    return o


def plain(o: Any) -> Any:
    """``o`` with numpy scalars as Python ones and keys as strings (for YAML)."""
    if isinstance(o, dict):
        return {str(k): plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [plain(v) for v in o]
    if hasattr(o, "item"):
        return o.item()
    return o
