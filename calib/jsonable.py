"""JSON and YAML for results (result.json, the store, diagnosis.json, best.yaml): numpy
values as plain ones."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


def json_default(o: Any) -> Any:
    """``json.dumps(default=...)`` for results: numpy arrays and scalars as plain values,
    anything else as its string."""
    if hasattr(o, "tolist"):
        return o.tolist()  # numpy arrays and numpy scalars alike
    return str(o)


def write_json_whole(path: Path, data: Any) -> None:
    """``data`` as JSON in ``path``, written beside it and moved over it: a reader in
    another thread or on another worker sees the old file or the new one, never half."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, default=json_default))
    tmp.replace(path)


def strict_json(data: Any, **kw: Any) -> str:
    """``data`` as standard JSON: numpy values as plain ones and a NaN or infinity as
    null (Python writes a bare NaN, which JavaScript's JSON.parse and strict readers
    refuse)."""

    def walk(o: Any) -> Any:
        if isinstance(o, dict):
            return {k: walk(v) for k, v in o.items()}
        if isinstance(o, list):
            return [walk(v) for v in o]
        return None if isinstance(o, float) and not math.isfinite(o) else o

    return json.dumps(walk(json.loads(json.dumps(data, default=json_default))), allow_nan=False, **kw)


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
