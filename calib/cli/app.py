"""The Typer app every command registers on, and what the commands share: reading
``--set`` pairs and ``--params-from``, and failing with one line."""

from __future__ import annotations

import os
import re
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from calib.config import parse_value
from calib.errors import CalibError

if TYPE_CHECKING:
    from calib.doe import Doe

INTERRUPTED_EXIT = 130  # Ctrl-C or SIGTERM (calib stop --now): stopped, resumes from the store


def _interrupt(signum: int, frame: object) -> None:
    # one is enough: a second (calib stop --now twice) would cut short the stopping of
    # the running LIGGGHTS and the store's last writes
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise KeyboardInterrupt


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM (calib stop --now, a batch system at its time limit) raised as Ctrl-C while
    the block runs: the running LIGGGHTS are stopped with their checkpoints kept, and the
    store is left stopped, where Python's own SIGTERM would end calib on the spot."""
    if threading.current_thread() is not threading.main_thread():  # only the main thread may
        yield
        return
    before = signal.signal(signal.SIGTERM, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, before)


app = typer.Typer(
    add_completion=True,
    no_args_is_help=True,
    pretty_exceptions_enable=False,  # main() turns errors into one line, bugs into a log
    context_settings={"help_option_names": ["-h", "--help"]},
    help="Calibrate DEM models of sand and soil with real LIGGGHTS. Cases and doe files are paths "
    "or shipped names (smoke/aor, kure2021/case, smoke/doe_aor).",
)


def _version(value: bool) -> None:
    if value:
        from calib import __version__

        typer.echo(f"calib {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="print calib's version and exit"
    ),
) -> None:
    """Calibrate DEM models of sand and soil with real LIGGGHTS."""


EXECUTORS = ("local", "dask")


def _fail(exc: Exception, code: int = 2) -> None:
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code)


def _overrides(pairs: list[str]) -> dict:
    out = {}
    for p in pairs:
        if "=" not in p:
            raise CalibError(f"--set expects NAME=VALUE, got '{p}' (e.g. --set mu_r=0.2)")
        k, v = p.split("=", 1)
        if not k.strip():
            raise CalibError(f"--set '{p}': no NAME before '=' (e.g. --set mu_r=0.2)")
        k, value = k.strip(), parse_value(v)
        if k in out and repr(out[k]) != repr(value):  # the last would win, silently (nan too)
            raise CalibError(f"--set {k} is given twice, as {out[k]!r} and {value!r}: keep the one you mean")
        out[k] = value
    return out


def folder_arg(text: str | Path) -> Path:
    """A folder option (--out, --mirror, --cache) as typed: an empty one is refused (it
    would be the current folder, filled without being asked for), and so is a file."""
    if isinstance(text, Path):  # a default, not typed
        return text
    if not text.strip():
        raise typer.BadParameter("is empty: name a folder (e.g. out/run1), or '.' for the current one")
    path = Path(text)
    if path.exists() and not path.is_dir():  # a file, a fifo, a device
        what = "a file" if path.is_file() else "not a folder"
        raise typer.BadParameter(f"{text} is {what}: name a folder")
    return path


def _params_from(path: Path | None) -> dict:
    """The calibrated parameters of an earlier campaign ({} for None): see
    :func:`calib.best.calibrated_parameters`."""
    from calib.best import calibrated_parameters

    return {} if path is None else calibrated_parameters(path)


def _say_handed_on(params_from: Path | None, handed: dict, doe: Doe) -> None:
    """Say what --params-from fixed (a wrong folder there changes every run), and where
    its campaign ran other particles or another law than the doe's conditions do
    (:func:`calib.best.handed_on_mismatch`)."""
    if params_from is None or not handed:
        return
    from calib.best import handed_on_mismatch
    from calib.space import point_text

    typer.echo(f"fixed from {params_from}: {point_text(handed)}", err=True)
    cases = [doe.case_for(c, {}, 1).data for c in doe.all_conditions()]
    if why := handed_on_mismatch(params_from, cases):
        typer.echo(f"note: {why}", err=True)


def _check_mirror(mirror: Path | None, mirror_beds: bool, *folders: Path) -> None:
    """--mirror-beds needs --mirror; --mirror is a folder apart from each of ``folders``
    (a campaign's, a diagnosis's and its cache): one of them or a folder inside it would
    copy the stores onto themselves (a file there :func:`folder_arg` refuses)."""
    if mirror is None:
        if mirror_beds:
            raise CalibError("--mirror-beds packs the beds into the mirror: give --mirror DIR too")
        return
    from calib.campaign.copy import within

    for folder in folders:
        if within(mirror, folder):
            raise CalibError(
                f"--mirror {mirror}: is the folder {folder} or inside it; give a folder elsewhere"
            )
    # a mirror that cannot be written is only said once the first run ends, and the
    # campaign goes on without its copy: found here, before the hours of runs
    if mirror.is_symlink() and not mirror.exists():  # mkdir would meet the link, not make a folder
        raise CalibError(f"--mirror {mirror}: is a link to {os.readlink(mirror)}, which does not exist")
    nearest = next(p for p in (mirror, *mirror.absolute().parents) if p.exists())
    try:  # tried, not asked (os.access): root passes every permission, yet not /proc or a read-only mount
        os.rmdir(tempfile.mkdtemp(prefix=".calib-mirror-check-", dir=nearest))
    except OSError as exc:
        raise CalibError(
            f"--mirror {mirror}: nothing can be written under {nearest} ({exc.strerror}); "
            "give a folder you can write"
        ) from None


def _comma_list(text: str | None, option: str = "the option") -> list[str] | None:
    """A comma-separated option as names (None when not given). An empty name (',,', or
    '' given on purpose) is a CalibError naming ``option``, not 'all' or a name ''."""
    if text is None:
        return None
    names = [c.strip() for c in text.split(",")]
    if not all(names):
        raise CalibError(f"{option} {text!r}: give names separated by commas (a,b), none of them empty")
    if twice := sorted({n for i, n in enumerate(names) if n in names[:i]}):
        raise CalibError(f"{option} {text!r}: {', '.join(twice)} given twice; name each once")
    return names


_DURATION = re.compile(r"(?:(\d+(?:\.\d+)?)h)?(?:(\d+(?:\.\d+)?)m)?(?:(\d+(?:\.\d+)?)s)?")


def _until(text: str | None, now: float) -> float | None:
    """``--until`` as an epoch deadline (None when not given): a clock time (14:55, local
    time) or a date and time (2026-12-22T14:55). One deadline for a chain of campaigns (a
    make target), where each ``--walltime`` would count anew. A clock time is its occurrence
    nearest to now, so 01:45 said at 23:06 is tomorrow's, while 14:55 said at 15:10 (a chain
    that overran) is past: a past deadline is a deadline too (the chain's later campaigns
    start nothing and exit 3)."""
    if text is None:
        return None
    from datetime import datetime

    t = text.strip()
    try:
        if re.fullmatch(r"\d{1,2}:\d{2}", t):
            h, m = (int(x) for x in t.split(":"))
            from datetime import timedelta

            today = datetime.fromtimestamp(now).replace(hour=h, minute=m, second=0, microsecond=0)
            near = min(
                (today + timedelta(days=d) for d in (-1, 0, 1)), key=lambda t: abs(t.timestamp() - now)
            )
            return near.timestamp()
        return datetime.fromisoformat(t).timestamp()
    except ValueError:
        raise CalibError(
            f"--until {text!r}: give a clock time (14:55, the nearest one to now) or a date and time (2026-12-22T14:55)"
        ) from None


def _walltime_s(text: str | None) -> float | None:
    """``--walltime`` in seconds (None when not given): 2h45m, 165m, 2.5h, 90s or
    HH:MM:SS. A bare H:MM is refused, since SLURM reads it as minutes:seconds."""
    if text is None:
        return None
    t = text.strip().lower()
    parts = t.split(":")
    if len(parts) == 3 and all(p.isdigit() for p in parts):
        s = int(parts[0]) * 3600 + int(parts[1]) * 60 + int(parts[2])
    else:
        m = _DURATION.fullmatch(t)
        if not t or m is None or not any(m.groups()):
            s = -1.0
        else:
            h, mi, se = (float(g) if g else 0.0 for g in m.groups())
            s = h * 3600 + mi * 60 + se
    if s <= 0:
        raise CalibError(
            f"--walltime {text!r}: give how long this campaign may run, as 2h45m, 165m, 2.5h "
            f"or 02:45:00 (hours:minutes:seconds)"
        )
    return float(s)
