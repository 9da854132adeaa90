"""Where the shipped templates and cases are.

In an installed wheel they sit inside the package (``calib/templates``,
``calib/cases``); in a source checkout they are the top-level ``templates/`` and
``cases/`` folders beside the package.
"""

from __future__ import annotations

import difflib
from pathlib import Path

from calib.errors import ConfigError

_PKG = Path(__file__).resolve().parent


def _find(name: str) -> Path:
    for candidate in (_PKG / name, _PKG.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"calib's '{name}' folder is missing (looked in {_PKG} and {_PKG.parent}); reinstall calib"
    )


def template_dir() -> Path:
    return _find("templates")


def cases_dir() -> Path:
    return _find("cases")


def find_case(name: str | Path) -> Path:
    """A case path as given, or a shipped case by name (``smoke/aor`` → cases/smoke/aor.yaml)."""
    p = Path(name)
    if p.is_file():
        return p
    if shipped := shipped_case(p):
        return shipped
    if not p.exists() and (hint := shipped_hint(p)):
        raise ConfigError(f"no such file, nor a shipped case or doe of that name; {hint}", p)
    return p  # let the loader report 'file not found' with the name the user gave


def shipped_case(name: str | Path) -> Path | None:
    """The shipped case or doe ``name`` names (``smoke/aor``, ``smoke/aor.yaml``), or None.
    Only the shipped cases are looked in: not the working folder."""
    p = Path(name)
    return next((c for c in (cases_dir() / p, cases_dir() / f"{p}.yaml") if c.is_file()), None)


def shipped_hint(name: str | Path) -> str | None:
    """For a name without a suffix (a mistyped shipped name, 'smoke/aorr'): the shipped
    names near it, or all of them. None for a path with a suffix."""
    p = Path(name)
    if p.suffix:
        return None
    shipped = sorted(str(f.relative_to(cases_dir()).with_suffix("")) for f in cases_dir().rglob("*.yaml"))
    close = difflib.get_close_matches(str(p), shipped, n=3)
    return f"did you mean {', '.join(close)}?" if close else f"shipped: {', '.join(shipped)}"


def find_stored_doe(source: str | Path, here: Path | None = None) -> Path | None:
    """The doe.yaml a store names (its ``doe`` meta ``source``), found again where the
    store was copied or published: a store from another checkout or machine names a path
    that may be gone, or stale (a deleted worktree's). Under a ``cases/`` folder, the same
    relative path in the current checkout (``here``, default the working folder), then
    the stored path, then the shipped cases; elsewhere, the stored path. None if none is
    a file."""
    p = Path(source)
    if not str(source):
        return None
    parts = p.parts
    if "cases" in parts:
        rel = Path(*parts[len(parts) - parts[::-1].index("cases") :])
        for cand in ((here or Path.cwd()) / "cases" / rel, p, cases_dir() / rel):
            if cand.is_file():
                return cand
        return None
    return p if p.is_file() else None
