"""A campaign's walltime (``calib run --walltime``) and why a campaign stopped.

Each new run is priced by its deck estimate (the part left after a checkpoint it would go
on from) and its bed's, both scaled by what this store's runs took against their
estimates; a run starts only if that ends before the walltime (:class:`StartWindow`,
checked on the worker as the run reaches a slot, at the ratio the campaign last wrote to
:data:`RATIO_FILE`: the runs of its own batch that ended before it count)."""

from __future__ import annotations

import time
from pathlib import Path

from calib.beds import bed_made
from calib.campaign.specs import RunSpec
from calib.checkpoint import resume_share
from calib.cost import bed_estimate, run_estimate_min, wall_ratio, wall_ratios
from calib.doe import Doe
from calib.errors import CampaignStopped
from calib.executors import StartWindow
from calib.jsonable import write_json_whole
from calib.store import RunRecord, RunState

#: the wall-time/estimate ratio a walltime's queued runs read (in the campaign folder)
RATIO_FILE = ".wall_ratio.json"


class Walltime:
    """The walltime of one invocation: ``seconds`` from ``since`` (epoch s; default: when
    :meth:`start` is called). Learns the wall-time/estimate ratio from the runs it sees
    end (:meth:`observe`)."""

    def __init__(
        self, seconds: float, doe: Doe, folder: Path, since: float | None = None, deadline: bool = False
    ):
        """``folder``: the campaign's (its beds and the ratio file the windows read).
        ``deadline``: ``seconds`` is what is left of a fixed deadline (``--until``), not
        a job's whole length: no run is said to be longer than any walltime."""
        self.seconds = seconds
        self.deadline = deadline
        self.since = since
        self.doe = doe
        self.beds_dir = Path(folder) / "beds"
        self.ratio_file = Path(folder) / RATIO_FILE
        self.ends_at: float | None = None  # epoch s, set by start()
        self._ratios: list[float] = []  # wall time / deck estimate of the completed runs
        self._estimates: dict[str, float] = {}  # a started run's deck estimate (s), by key
        self.too_long: list[str] = []  # runs longer than the whole walltime, for the stop message

    def start(self, records: list[RunRecord]) -> None:
        """Start the clock; the stored runs give the first ratios."""
        self.ends_at = (self.since if self.since is not None else time.time()) + self.seconds
        self._ratios = wall_ratios(self.doe, records)
        self._write_ratio()

    def window(self, key: str, spec: RunSpec, run_dir: Path) -> StartWindow | None:
        """When the run may still start (None before :meth:`start`). A run that would
        not end within a whole walltime is noted for the stop message."""
        if self.ends_at is None:
            return None
        est_s = run_estimate_min(self.doe, spec.condition, spec.point, spec.replicate) * 60
        self._estimates[key] = est_s
        est_s *= 1.0 - (resume_share(run_dir) or 0.0)
        ratio = wall_ratio(self._ratios)
        bed = bed_estimate(self.doe, spec.condition, spec.point, spec.replicate)
        bed_dir = self.beds_dir / bed[0] if bed else None
        bed_s = bed[1] * 60 if bed and not bed_made(bed_dir) else 0.0
        # longer than a whole walltime, it would never start: said once stopped
        if not self.deadline and (est_s + bed_s) * ratio > self.seconds:
            self.too_long.append(
                f"{spec.condition} seed {spec.replicate}, {duration_text((est_s + bed_s) * ratio)}"
            )
        return StartWindow(
            self.ends_at, est_s, bed_s, str(bed_dir) if bed_s else "", ratio, str(self.ratio_file)
        )

    def observe(self, rec: RunRecord) -> None:
        """A run that ended: a completed one refines the ratio."""
        if rec.status == RunState.COMPLETED and rec.wall_s and self._estimates.get(rec.key):
            self._ratios.append(rec.wall_s / self._estimates[rec.key])
            self._write_ratio()  # the batch's queued runs read it as they reach a slot

    def _write_ratio(self) -> None:
        try:
            self.ratio_file.parent.mkdir(parents=True, exist_ok=True)
            write_json_whole(self.ratio_file, {"ratio": wall_ratio(self._ratios), "runs": len(self._ratios)})
        except OSError:  # the windows keep the ratio they were queued with
            pass


def duration_text(seconds: float) -> str:
    """A duration as people read it: '40 s', '25 min', '2.5 h'."""
    if seconds < 60:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 3600 else f"{seconds / 3600:.1f} h"


def stop_error(
    name: str, store_path: Path, not_started: int, too_late: int, walltime: Walltime | None
) -> CampaignStopped:
    """What stopped campaign ``name``: a stop request, ``too_late`` queued runs that would
    have ended after its walltime, or both (``not_started`` in all)."""
    ends_at = walltime.ends_at if walltime else None
    end = time.strftime("%H:%M", time.localtime(ends_at)) if ends_at else ""
    requested = not_started - too_late
    why, detail = [], []
    if too_late:
        if walltime and walltime.deadline:  # --until: the clock time given, not a length
            why.append(
                "reached its --until deadline" + (f" ({end})" if walltime.seconds > 0 else ", passed already")
            )
        else:
            why.append(
                f"reached its walltime ({duration_text(walltime.seconds if walltime else 0)}, to {end})"
            )
        detail.append(f"{too_late} queued simulation(s) would have ended after {end} by their estimate")
    if walltime and walltime.too_long:
        detail.append(
            f"{len(walltime.too_long)} of them would not end within a whole walltime this long "
            f"({'; '.join(walltime.too_long[:3])}): give a longer --walltime, or none (a long pass "
            f"writes checkpoints, and one killed at a job's end goes on from them in the next job)"
        )
    if requested:
        why.append("stopped on request")
        detail.append(f"{requested} queued simulation(s) did not start on the request")
    never_fits = bool(walltime and walltime.too_long)  # the same walltime again stops on them again
    return CampaignStopped(
        f"campaign {name} {' and '.join(why)} once its running simulations ended; "
        f"{'; '.join(detail)}. Every finished run is in {store_path}; the same calib run "
        f"command resumes it" + (", with a longer --walltime" if never_fits else ""),
        not_started,
        by_walltime=bool(too_late),
        never_fits=never_fits,
    )
