"""Helpers shared by the tests."""

from __future__ import annotations

import shutil
import subprocess
import time
from pathlib import Path

from calib.resources import cases_dir

TINY_DOE = """\
name: tiny
case: {case}
set:
  particles.count: 500
  cylinder.settle_s: 0.12
  cylinder.lift_height_m: 0.07
  cylinder.rest_s: 0.15
parameters:
  mu_r: {{bounds: [0.05, 0.5], start: 0.1, step: 0.1}}
targets:
  - {{measure: angle_deg, mean: 24.0, sd: 1.0, n: 5}}
design: {{kind: lhs, runs: 2, seed: 3}}
optimiser: {{kind: surrogate, replicates: 1, verify_replicates: 2, seed: 0}}
budget: {budget}
jobs: {jobs}
"""


def tiny_doe(folder: Path, budget: int = 4, jobs: int = 1) -> Path:
    """A doe.yaml of tiny angle-of-repose piles (about 5 s a run)."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "doe.yaml"
    p.write_text(
        TINY_DOE.format(case=(cases_dir() / "smoke" / "aor.yaml").resolve(), budget=budget, jobs=jobs)
    )
    return p


TWIN_DOE = """\
name: twins
case: {case}
conditions:
  w0: {{tool.kind: ripper, tool.element: O1}}
  w2: {{tool.kind: ripper, tool.element: O2}}
targets:
  - {{measure: draught_N, condition: w0, mean: 41.0, sd: 1.0}}
  - {{measure: draught_N, condition: w2, mean: 42.0, sd: 1.0}}
design: {{kind: table, table: [{{}}]}}
optimiser: {{kind: none, replicates: 2}}
budget: 4
"""


def twin_doe(folder: Path) -> Path:
    """A doe.yaml of two smoke sand-bin conditions with the same decks: katinas2025's
    ripper elements O1 and O2, one mesh here."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "doe.yaml"
    p.write_text(TWIN_DOE.format(case=(cases_dir() / "smoke" / "sandbin.yaml").resolve()))
    return p


ROOT = Path(__file__).resolve().parent.parent


def paper_smoke(tmp_path: Path, target: str, tables: list[str]) -> None:
    """Run a paper's make target at smoke scale and check its comparison report. Each
    paper has a test file of its own so that pytest-xdist (``--dist loadfile``) spreads
    the three over both workers."""
    # one simulation at a time: the other test worker may be running LIGGGHTS too
    proc = subprocess.run(
        ["make", "-C", str(ROOT), target, "SCALE=smoke", "RUNJOBS=1", f"OUT={tmp_path}"],
        capture_output=True,
        text=True,
        timeout=1500,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    report = (tmp_path / "smoke" / f"{target}_comparison.md").read_text()
    for t in tables:
        assert t in report
    assert "calib" in report and "n/a (n" not in report


def can_make() -> bool:
    """The source tree's Makefile and the installed calib command are both here."""
    return (ROOT / "Makefile").is_file() and shutil.which("calib") is not None


class StopAfter:
    """An executor that runs each job in order through execute_claimed (whose simulation each
    test patches in) and writes a stop request once ``n`` runs have finished, as a
    user's `calib stop` during the n-th run would."""

    def __init__(self, folder, n):
        self.folder, self.n, self.jobs = folder, n, []

    def submit(self, fn, *args):
        from concurrent.futures import Future

        self.jobs.append((fn, args))
        return Future()

    def as_completed(self, futures):
        from calib.executors import request_stop

        for i, ((fn, args), f) in enumerate(zip(self.jobs, futures, strict=True)):
            f.set_result(fn(*args))
            if i + 1 == self.n:
                request_stop(self.folder)
            yield f
        self.jobs = []

    def shutdown(self):
        pass


def completed(wall_s: float, angle_deg: float = 30.0) -> dict:
    """What execute_run returns for a completed pile run of ``wall_s`` seconds."""
    return {
        "status": "completed",
        "measures": {"angle_deg": angle_deg},
        "message": "",
        "wall_s": wall_s,
        "loop_s": 0.0,
        "started": time.time() - wall_s,  # as execute_run stamps it
    }
