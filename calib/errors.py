"""The small error hierarchy of calib.

Every error a user can cause carries enough context to fix it: the file (and line
where there is one), the key or variable, and what was expected. Failed *runs* are
not exceptions: they are :class:`calib.runner.Outcome` values recorded as data.
"""

from __future__ import annotations

from pathlib import Path


class CalibError(Exception):
    """Base class of every error calib raises on purpose."""


class ConfigError(CalibError):
    """A case file or doe.yaml is invalid.

    ``file``, ``line`` (1-based, or None) and ``key`` (dotted path, e.g.
    ``parameters.E.bounds``) locate the problem.
    """

    def __init__(
        self, message: str, file: str | Path | None = None, line: int | None = None, key: str | None = None
    ):
        self.file = str(file) if file is not None else None
        self.line = line
        self.key = key
        self.message = message
        where = []
        if self.file:
            where.append(self.file + (f":{line}" if line else ""))
        if key:
            where.append(f"key '{key}'")
        prefix = ", ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class CampaignStopped(CalibError):
    """A campaign stopped on request (``calib stop``) or at its walltime (``calib run
    --walltime``) once its running simulations ended. Every finished run is in its
    store; ``calib run`` with the same doe resumes it."""

    def __init__(
        self,
        message: str,
        not_started: int = 0,
        by_walltime: bool = False,
        never_fits: bool = False,
        failing: bool = False,
        unrun: bool = False,
    ):
        self.not_started = not_started
        self.by_walltime = by_walltime
        self.never_fits = never_fits  # a run left is longer than the whole walltime
        self.failing = failing  # every run it started failed alike: what is left would too
        self.unrun = unrun  # runs of its search ended without a result: not concluded on them
        super().__init__(message)


class TemplateError(CalibError):
    """A deck template cannot be rendered (missing variable, unknown template)."""


class GeometryError(CalibError):
    """An STL mesh is missing, unreadable or degenerate, or a generated tool cannot be built.

    ``key`` (or None) names the builder's argument at fault (``width_m``), so that the
    caller can name the case key a user has to change."""

    def __init__(self, message: str, key: str | None = None):
        self.key = key
        super().__init__(message)


class ParseError(CalibError):
    """A LIGGGHTS output file is missing, truncated or not what was expected."""

    def __init__(self, message: str, file: str | Path | None = None):
        self.file = str(file) if file is not None else None
        super().__init__(f"{self.file}: {message}" if self.file else message)


class LiggghtsNotFound(CalibError):
    """The ``liggghts`` executable is not on PATH."""


class LiggghtsError(CalibError):
    """LIGGGHTS is there but does not answer as it must (its version probe)."""


def did_you_mean(name: str, known) -> str:
    """' (did you mean 'x'?)' for the closest of ``known`` to a misspelt ``name``, or ''."""
    import difflib

    hint = difflib.get_close_matches(str(name), [str(k) for k in known], n=1)
    return f" (did you mean '{hint[0]}'?)" if hint else ""


def is_machine_fault(exc: BaseException) -> bool:
    """Whether ``exc``, met while measuring a finished run, is the machine's rather than
    the run's: an OSError other than a missing file (a full disk, a lost mount). Such a
    run is no result, and must run again rather than stand as a failed measure."""
    return isinstance(exc, OSError) and not isinstance(exc, (FileNotFoundError, IsADirectoryError))


def with_article(word: str) -> str:
    """``word`` with its indefinite article, for messages: 'a sandbin', 'an angle_of_repose'."""
    return f"{'an' if word[:1].lower() in 'aeiou' else 'a'} {word}"
