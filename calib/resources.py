"""Where the shipped templates and cases are.

In an installed wheel they sit inside the package (``calib/templates``,
``calib/cases``); in a source checkout they are the top-level ``templates/`` and
``cases/`` folders beside the package.
"""

from __future__ import annotations

from pathlib import Path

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
    for cand in (cases_dir() / p, cases_dir() / f"{p}.yaml"):
        if cand.is_file():
            return cand
    return p  # let the loader report 'file not found' with the name the user gave
