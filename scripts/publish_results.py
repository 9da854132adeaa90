#!/usr/bin/env python3
"""Copy a paper flow's campaign stores (no run folders) into results/ and rebuild its
comparison from those copies alone, so anyone can re-read them after the machine is gone.

    python scripts/publish_results.py kure2021 [--scale reduced] [--out-root out]

reads out/<scale>/<campaign>/campaign.sqlite for the paper's campaigns (see CAMPAIGNS)
and writes results/<scale>/<paper>/<campaign>/campaign.sqlite (with each bed's record,
beds/<id>/bed.json) plus comparison.md,
comparison.json and the PNGs (``calib paper``). A campaign that has not run is skipped.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from calib.campaign.copy import copy_campaign
from calib.errors import CalibError
from calib.store import STORE_FILE

# the campaign folders of each flow, in the order `calib paper` takes them
CAMPAIGNS = {
    "kure2021": ["kure2021", "kure2021_table3"],
    "katinas2025": ["katinas2025_aor", "katinas2025_sandbin", "katinas2025_aor_check"],
    "ucgul2020": ["ucgul2020", "ucgul2020_body"],
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paper", choices=sorted(CAMPAIGNS))
    ap.add_argument("--scale", default="reduced")
    ap.add_argument("--out-root", type=Path, default=Path("out"))
    ap.add_argument("--results-root", type=Path, default=Path("results"))
    a = ap.parse_args()
    dest = a.results_root / a.scale / a.paper
    folders = []
    for name in CAMPAIGNS[a.paper]:
        src = a.out_root / a.scale / name / STORE_FILE
        folder = dest / name
        if src.is_file():
            try:
                print(f"copied {src} -> {copy_campaign(src.parent, folder)}")
            except CalibError as exc:  # the published store holds runs this one lacks
                print(f"error: {exc}", file=sys.stderr)
                return 1
        folders.append(str(folder))
    # this interpreter's calib (from the checkout when run in it), not whichever `calib` PATH finds
    cmd = [sys.executable, "-m", "calib", "paper", a.paper, *folders, "--out", str(dest / "comparison.md")]
    print(" ".join(cmd))
    return subprocess.run(cmd, check=False).returncode


if __name__ == "__main__":
    sys.exit(main())
