#!/usr/bin/env python3
"""Steady draught of a tool pass's force trace over a travel window, with calib's own
parser and measure: for a run that stopped before its end (a timeout), whose
``post/force.txt`` still holds the travel it reached.

Usage: python scripts/trace_window.py RUN/post/force.txt X0_M X1_M [more force.txt files]

The travel is the deck's ``xref_m`` column (the tool's displacement from its start, m);
the draught is -fx_N. Prints, per file, the travel reached and the window's draught,
its batch-means SE (calib.measures.steady_force), the vertical force and the energy.
"""

from __future__ import annotations

import sys

import pandas as pd

from calib import measures
from calib.parsers import read_fix_print


def window(path: str, x0: float, x1: float) -> str:
    raw = read_fix_print(path)
    trace = pd.DataFrame(
        {
            "t_s": raw["t_s"],
            "x_m": raw["xref_m"],
            "Fx_N": -raw["fx_N"],
            "Fy_N": raw["fy_N"],
            "Fz_N": raw["fz_N"],
        }
    )
    sf = measures.steady_force(trace, window_m=(x0, x1))
    energy = measures.energy_J(trace, (x0, x1))
    return (
        f"{path}: travel reached {trace['x_m'].max():.3f} m; window [{x0}, {x1}] m: "
        f"draught {sf.draught_N:.2f} N (SE {sf.draught_se_N:.2f}, {sf.n_samples} samples), "
        f"vertical {sf.vertical_N:.2f} N, energy {energy:.2f} J"
    )


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__)
        return 2
    x0, x1 = float(argv[1]), float(argv[2])
    for path in [argv[0], *argv[3:]]:
        print(window(path, x0, x1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
