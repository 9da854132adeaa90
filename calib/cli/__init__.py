"""The ``calib`` command line: a thin layer over the library.

Each command parses its arguments, calls one library function and prints what a
user needs; errors become one clear line and exit code 2 (bad input) or 1 (failed run).
"""

from __future__ import annotations

import time
import warnings
from importlib import import_module
from pathlib import Path

import typer

from calib.cli.app import app
from calib.errors import CalibError

__all__ = ["app", "main"]

_PYTHON_SHOWWARNING = warnings.showwarning

# each module registers its commands on ``app``; --help lists them in this order
for _module in ("cases", "campaigns", "diagnosing"):
    import_module(f"calib.cli.{_module}")


_PACKAGE = str(Path(__file__).resolve().parent.parent)


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """calib's own warnings (dropped STL triangles) as the user's line, 'warning: ...',
    not Python's file, line number and source line; others as Python shows them."""
    if str(filename).startswith(_PACKAGE):
        typer.echo(f"warning: {message}", err=True)
    else:
        _PYTHON_SHOWWARNING(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> None:
    """The ``calib`` command: user errors become one line and exit code 2, a bug a short
    message pointing to a log file that holds the traceback (exit code 1)."""
    warnings.showwarning = _one_line_warning
    try:
        app(args=argv, standalone_mode=True)
    except CalibError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise SystemExit(2) from None
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        typer.echo(f"error: {where}{exc.strerror or exc}", err=True)
        raise SystemExit(2) from None
    except Exception as exc:  # a bug: keep the traceback for a report, not on the screen
        import tempfile
        import traceback

        # a fresh file of its own (mkstemp: no overwrite by a crash in the same second, no
        # symlink followed), named by the time for the reader
        fd, name = tempfile.mkstemp(prefix=time.strftime("calib-crash-%Y%m%d-%H%M%S-"), suffix=".log")
        with open(fd, "w") as f:
            f.write(traceback.format_exc())
        log = Path(name)
        typer.echo(
            f"calib failed unexpectedly ({type(exc).__name__}: {exc}). The traceback is in {log}; "
            "please attach it to a bug report.",
            err=True,
        )
        raise SystemExit(1) from None
