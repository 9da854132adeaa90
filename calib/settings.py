"""Named tuning constants: frozen dataclasses whose fields a doe.yaml may override.

:func:`from_mapping` is the one rule for reading such overrides (the surrogate's
``optimiser.settings``, the diagnosis's ``diagnosis:``): unknown names and values of the
wrong kind are refused with the key named, also as the exception's ``setting`` (so a
caller can point at its line).
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any, TypeVar

from calib.errors import did_you_mean

T = TypeVar("T")


def _check_number(name: str, v: float, default: float, bounds: tuple[float, float] | None) -> None:
    """A tuning number keeps its default's sign (a count, a margin, a fraction: none of
    them is negative where its default is not) and stays within ``bounds`` (a class's
    ``RANGES``: a probability in (0, 1)); TypeError naming it otherwise."""
    if not math.isfinite(v):
        raise TypeError(f"{name}: {v!r} is not a finite number")
    if default > 0 and v <= 0 or default == 0 and v < 0:
        raise TypeError(
            f"{name}: {v!r} must be {'> 0' if default > 0 else '>= 0'} (its default is {default!r})"
        )
    if bounds and not bounds[0] <= v <= bounds[1]:
        raise TypeError(f"{name}: {v!r} is not within [{bounds[0]:g}, {bounds[1]:g}]")


def from_mapping(cls: type[T], values: dict[str, Any] | None) -> T:
    """``cls``'s defaults with ``values`` on top. KeyError names unknown keys; TypeError a
    value whose kind differs from the default's (an integer, a number, a pair
    [low, high] with 0 < low < high, or a text among ``cls.CHOICES[name]``)."""
    if values is not None and not isinstance(values, dict):
        raise TypeError(f"expected a mapping NAME: value, got {values!r}")
    defaults, values = cls(), dict(values or {})
    names = [f.name for f in fields(cls)]
    bad = sorted(set(values) - set(names))
    if bad:
        exc = KeyError(", ".join(bad) + did_you_mean(bad[0], names))
        exc.setting = bad[0]  # type: ignore[attr-defined]
        raise exc
    ranges, choices = getattr(cls, "RANGES", {}), getattr(cls, "CHOICES", {})
    out = {}
    for k, v in values.items():
        try:
            out[k] = _value(k, v, getattr(defaults, k), choices.get(k), ranges.get(k))
        except TypeError as exc:
            exc.setting = k  # type: ignore[attr-defined]
            raise
    return cls(**out)


def _value(k: str, v: Any, d: Any, choices: Any, bounds: tuple[float, float] | None) -> Any:
    """Setting ``k``'s value ``v`` checked against the kind of its default ``d``;
    TypeError naming it otherwise."""
    if isinstance(d, bool):
        if not isinstance(v, bool):
            raise TypeError(f"{k}: {v!r} is not true or false")
    elif isinstance(d, tuple):
        ok = isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v)
        if not ok or not 0 < v[0] < v[1]:
            raise TypeError(f"{k}: {v!r} is not a pair [low, high] with 0 < low < high")
        v = (float(v[0]), float(v[1]))
    elif isinstance(d, str):
        if not isinstance(v, str) or (choices and v not in choices):
            raise TypeError(f"{k}: {v!r} is not one of {', '.join(choices or ('a text',))}")
    elif isinstance(v, bool) or not isinstance(v, int if isinstance(d, int) else (int, float)):
        raise TypeError(f"{k}: {v!r} is not a{'n integer' if isinstance(d, int) else ' number'}")
    else:
        _check_number(k, v, d, bounds)
    return v
