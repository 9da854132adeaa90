"""Named tuning constants: frozen dataclasses whose fields a doe.yaml may override.

:func:`from_mapping` is the one rule for reading such overrides (the surrogate's
``optimiser.settings``, the diagnosis's ``diagnosis:``): unknown names and values of the
wrong kind are refused with the key named.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any, TypeVar

T = TypeVar("T")


def from_mapping(cls: type[T], values: dict[str, Any] | None) -> T:
    """``cls``'s defaults with ``values`` on top. KeyError names unknown keys; TypeError a
    value whose kind differs from the default's (an integer, a number, a pair
    [low, high] with 0 < low < high, or a text among ``cls.CHOICES[name]``)."""
    if values is not None and not isinstance(values, dict):
        raise TypeError(f"expected a mapping NAME: value, got {values!r}")
    defaults, values = cls(), dict(values or {})
    bad = sorted(set(values) - {f.name for f in fields(cls)})
    if bad:
        raise KeyError(", ".join(bad))
    out = {}
    for k, v in values.items():
        d = getattr(defaults, k)
        if isinstance(d, tuple):
            ok = isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v)
            if not ok or not 0 < v[0] < v[1]:
                raise TypeError(f"{k}: {v!r} is not a pair [low, high] with 0 < low < high")
            v = (float(v[0]), float(v[1]))
        elif isinstance(d, str):
            choices = getattr(cls, "CHOICES", {}).get(k)
            if not isinstance(v, str) or (choices and v not in choices):
                raise TypeError(f"{k}: {v!r} is not one of {', '.join(choices or ('a text',))}")
        elif isinstance(v, bool) or not isinstance(v, int if isinstance(d, int) else (int, float)):
            raise TypeError(f"{k}: {v!r} is not a{'n integer' if isinstance(d, int) else ' number'}")
        out[k] = v
    return cls(**out)
