"""A campaign's progress as its user sees it.

On a terminal: rich bars, one for the campaign (runs done of the budget, time left, the
best run's target values against their bands) and one per running LIGGGHTS job (its
stage and step, from the progress.json the job writes). Anywhere else (a log file, CI):
one plain line per finished run, and every ``heartbeat_s`` one line on the running jobs,
so a log of hour-long passes shows they are alive.
"""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from calib.executors import read_progress, stage_left_s, stage_text
from calib.space import Target, point_text
from calib.store import RunRecord


class CampaignProgress:
    """Runs done, best so far, time per run and time left."""

    def __init__(self, budget: int, stream: Any = None):
        # the stream of the moment, not of import time (a test or a caller may swap it)
        stream = stream if stream is not None else sys.stderr
        self.budget, self.stream = budget, stream
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.t0 = time.monotonic()
        self.started = 0
        self.finished = 0  # finished by this process: the time per run is measured on these
        self.jobs = 1
        # their whole LIGGGHTS wall times (s): a pass that went on from a checkpoint took
        # minutes here but an hour in all, which the next passes will take again
        self._walls: list[float] = []
        self.line = ""  # the last summary line
        self.tick_s = 2.0
        self.heartbeat_s = 300.0  # off a terminal: a line on the running jobs this often
        self._last_beat = self.t0
        self._lock = threading.Lock()
        self._bars: Any = None  # rich.progress.Progress, once started on a terminal
        self._campaign_task: Any = None
        self._job_tasks: dict[str, Any] = {}
        self._said: set[str] = set()  # the kinds of warning already written
        # (job, stage) -> (time, step) of the first progress seen in that stage, for its rate
        self._stage_start: dict[tuple[str, str], tuple[float, int]] = {}

    def start(
        self, name: str, jobs: int, stored: int, out: Path, bed: bool = False, validation: int = 0
    ) -> None:
        """One line before the first run: in a bin, a first run also fills its settled
        bed, so minutes can pass before the first update. ``validation``: the runs at the
        chosen point that follow the budget's (a campaign whose budget is spent still has
        them to run)."""
        self.jobs = max(1, jobs)
        extra = "; first runs also fill the shared settled bed" if bed else ""
        then = f", then {validation} validation runs at the chosen point" if validation else ""
        self.stream.write(
            f"campaign {name}: at most {self.budget} runs{then}, {jobs} at a time, {stored} already "
            f"in the store ({out}){extra}\n"
        )
        self.stream.flush()
        if self.tty:
            self._start_bars(stored)

    def _start_bars(self, done: int) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        self._bars = Progress(
            TextColumn("{task.description}"),
            BarColumn(bar_width=24),
            MofNCompleteColumn(),
            TextColumn("{task.fields[extra]}"),
            console=Console(file=self.stream),
            auto_refresh=False,  # refreshed on each update and tick: no thread of its own
        )
        self._bars.start()
        self._campaign_task = self._bars.add_task("runs", total=self.budget, completed=done, extra="")

    def update(
        self,
        done: int,
        rec: RunRecord | None,
        best: dict[str, float] | None,
        reused: int,
        targets: list[Target] | None = None,
    ) -> None:
        """``best``: the target values (in the targets' units) of the best run so far."""
        el = time.monotonic() - self.t0
        self.finished += rec is not None
        left = max(self.budget - done, 0)
        best_text = ""
        if best and targets:
            best_text = "best " + ", ".join(
                f"{t.measure} {best[t.name]:.4g} (target {t.mean:.4g} ± {t.sd:.2g})"
                for t in targets
                if t.name in best
            )
        if rec is not None and rec.wall_s:  # a run that took a twin's result took none
            self._walls.append(float(rec.wall_s))
        if self.finished:
            per = el / self.finished
            if self._walls:  # never less than the passes' own length shared by the jobs
                per = max(per, float(np.median(self._walls)) / self.jobs)
            timing = f"{per:.0f} s/run, about {per * left / 60:.0f} min left"
        else:
            timing = "timing after the first run"
        last = _last_text(rec, targets) if rec is not None else ""
        self._warn(rec)
        runs = f"runs {done}/{self.budget}" + (f" ({reused} reused)" if reused else "")
        self.line = " | ".join(x for x in (runs, best_text, timing, last) if x)
        with self._lock:
            if self._bars is not None:
                extra = " | ".join(x for x in (timing, best_text) if x)
                self._bars.update(self._campaign_task, completed=done, total=self.budget, extra=extra)
                self._bars.refresh()
                return
        self.stream.write(self.line + "\n")
        self.stream.flush()

    def _warn(self, rec: RunRecord | None) -> None:
        """A finished run's warnings about the case itself (its measures' ``*_warning``),
        each kind said once per campaign, from the first run that has it: it holds for
        every run of the case, with figures that differ a little from run to run."""
        for key, text in sorted((rec.measures or {}).items() if rec is not None else ()):
            if key.endswith("_warning") and isinstance(text, str) and key not in self._said:
                self._said.add(key)
                self.note(f"  warning ({rec.condition} seed {rec.replicate}): {text}")

    def note(self, line: str) -> None:
        """One line above the bars (on a terminal) or in the log."""
        with self._lock:
            if self._bars is not None:
                self._bars.console.print(line, markup=False, highlight=False)
                return
        self.stream.write(line + "\n")
        self.stream.flush()

    def tick(self, running: dict[str, tuple[str, Path]]) -> None:
        """On a terminal: a bar per running job (``running``: key -> (label, run
        folder)), from the progress.json it writes; finished jobs' bars go. Elsewhere:
        one line on the running jobs every ``heartbeat_s``."""
        if self._bars is None:
            self._heartbeat(running)
            return
        with self._lock:
            for key in [k for k in self._job_tasks if k not in running]:
                self._bars.remove_task(self._job_tasks.pop(key))
            for key, (label, run_dir) in running.items():
                p = read_progress(run_dir)
                if p is None and key not in self._job_tasks:
                    continue  # submitted, not yet started by a worker: no bar for a queue
                p = p or {}
                total = p.get("total") or None
                if key not in self._job_tasks:
                    self._job_tasks[key] = self._bars.add_task(f"  {label}", total=total, extra="starting")
                stage = stage_text(p)
                self._bars.update(self._job_tasks[key], completed=p.get("step", 0), total=total, extra=stage)
            self._bars.refresh()

    def _heartbeat(self, running: dict[str, tuple[str, Path]]) -> None:
        now = time.monotonic()
        if not running or now - self._last_beat < self.heartbeat_s:
            return
        self._last_beat = now
        # the pool takes every job at once: those without a progress file are queued, and
        # a count says more about them than a label each
        states = [(key, label, read_progress(run_dir)) for key, (label, run_dir) in running.items()]
        jobs = [
            f"{label} {stage_text(p)}{self._stage_left(key, p)}" for key, label, p in states if p is not None
        ]
        waiting = sum(p is None for _, _, p in states)
        if waiting:
            jobs.append(f"{waiting} queued or starting")
        self.stream.write(f"  running ({(now - self.t0) / 60:.0f} min in): " + "; ".join(jobs) + "\n")
        self.stream.flush()

    def _stage_left(self, key: str, p: dict[str, Any]) -> str:
        """', about N min left' in a job's stage, at the rate since the stage began (the
        job's own timestamps: a campaign's mean time per run says nothing about a run five
        times larger than the others); a file without its stage's start (an older calib's)
        is timed from this campaign's first sighting; '' until the step moved."""
        since = None
        if "stage_t" not in p and isinstance(p.get("t"), int | float):
            since = self._stage_start.setdefault((key, p.get("stage")), (p["t"], p.get("step")))
        left_s = stage_left_s(p, since)
        return "" if left_s is None else f", about {left_s / 60:.0f} min left"

    def close(self) -> None:
        with self._lock:
            if self._bars is not None:
                self._bars.stop()
                self._bars = None
                if self.line:  # the final state, as a plain line that stays in the scrollback
                    self.stream.write(self.line + "\n")
                    self.stream.flush()


class StepProgress:
    """Live progress of one LIGGGHTS run: an updating line on a terminal, plain
    log lines (every 10 %) otherwise."""

    def __init__(self, label: str = "", stream=None):
        self.stream, self.label = (stream if stream is not None else sys.stderr), label
        self.tty = self.stream.isatty()
        self.t0 = time.monotonic()
        self.last_decile: dict[str, int] = {}

    def __call__(self, stage: str, step: int, total: int) -> None:
        if total <= 0:
            return
        frac = min(step / total, 1.0)
        el = time.monotonic() - self.t0
        # no estimate from the first per cent: start-up dominates it
        eta = f"ETA {el / frac - el:4.0f} s" if frac > 0.01 else "ETA after 1 %"
        text = f"{self.label}{stage}: step {step}/{total} ({100 * frac:4.1f} %), {el:5.0f} s elapsed, {eta}"
        if self.tty:
            self.stream.write("\r" + text + " " * 4)
            self.stream.flush()
        else:
            dec = int(frac * 10)
            if dec > self.last_decile.get(stage, -1):
                self.last_decile[stage] = dec
                self.stream.write(text + "\n")
                self.stream.flush()

    def done(self) -> None:
        if self.tty:
            self.stream.write("\n")


def _last_text(rec: RunRecord, targets: list[Target] | None) -> str:
    """'last: test11 seed 1 (search) at e 0.3, Y 6.25e+06 completed: draught_N 5158, ...':
    where the run was, and what it gave on its condition's targets."""
    at = f" at {point_text(rec.params)}" if rec.params else ""
    text = f"last: {rec.condition} seed {rec.replicate} ({rec.phase}){at} {rec.status}"
    got = [
        f"{t.measure} {rec.measures[t.measure]:.4g}"
        for t in targets or []
        if t.condition == rec.condition and isinstance(rec.measures.get(t.measure), (int, float))
    ]
    return text + (": " + ", ".join(got) if got else "")
