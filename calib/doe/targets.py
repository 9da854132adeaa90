"""A doe's measured targets: each one's condition and measure checked, a recorded trace
read into its mean and scatter (``targets:`` and ``validation.targets``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from calib.config import MEASURES_BY_TEST, Case, validate
from calib.doe.schema import TARGET_SCHEMA, doe_error
from calib.errors import did_you_mean
from calib.space import Target


def load_targets(raw: Any, path: Path, key: str, conditions: dict) -> list[Target]:
    out = []
    seen: dict[tuple[str, str, Any], str] = {}
    for i, t in enumerate(raw or []):
        tkey = f"{key}[{i}]"
        v = validate(t, TARGET_SCHEMA, path, tkey + ".")
        if not v["condition"] and len(conditions) > 1:
            raise doe_error(
                f"a target needs its condition where the doe has several ({', '.join(conditions)})",
                t,
                tkey + ".condition",
                path,
            )
        cond = v["condition"] or next(iter(conditions))
        same = (v["measure"], cond, tuple(v["window_m"] or ()))
        if same in seen:  # two means for one quantity: the fit would chase both
            raise doe_error(
                f"{seen[same]} already targets {v['measure']} in condition {cond}"
                + (f" over window_m {list(v['window_m'])}" if v["window_m"] else ""),
                t,
                tkey,
                path,
            )
        seen[same] = tkey
        if cond not in conditions:
            raise doe_error(
                f"unknown condition '{cond}'; defined: {', '.join(conditions)}",
                t,
                tkey + ".condition",
                path,
                "condition",
            )
        trace = None
        win = None
        if v["window_m"] is not None:  # checked by travel_window
            win = (float(v["window_m"][0]), float(v["window_m"][1]))
        if v["trace"]:
            tp = (path.parent / v["trace"]).resolve()
            if not tp.is_file():
                raise doe_error(f"trace file not found: {tp}", t, tkey + ".trace", path, "trace")
            col = "Fx_N" if v["measure"].startswith("draught") else "Fz_N"
            trace = _read_trace(
                tp, col, lambda msg, t=t, tkey=tkey: doe_error(msg, t, tkey + ".trace", path, "trace")
            )
            sel = trace if win is None else trace[(trace.x_m >= win[0]) & (trace.x_m <= win[1])]
            if len(sel) < 2:
                lo, hi = float(trace.x_m.min()), float(trace.x_m.max())
                raise doe_error(
                    f"trace {tp} has {len(sel)} sample(s) in window_m [{win[0]:g}, {win[1]:g}]; it "
                    f"covers x_m {lo:g}-{hi:g}: move the window inside it",
                    t,
                    tkey + ".window_m",
                    path,
                    "window_m",
                )
            if v["mean"] is None:
                v["mean"] = float(sel[col].mean())
            if v["sd"] is None:
                v["sd"] = float(sel[col].std(ddof=1))
                if not v["sd"] > 0:  # a flat trace: every miss would be infinitely many sd
                    raise doe_error(
                        f"trace {tp} is flat in window_m (sd 0): give the target's sd, the spread between "
                        "repeated tests, as sd",
                        t,
                        tkey + ".sd",
                        path,
                        "trace",
                    )
        if v["mean"] is None or v["sd"] is None:
            raise doe_error("a target needs mean and sd (or a trace to take them from)", t, tkey, path)
        out.append(
            Target(
                v["name"] or f"{v['measure']}@{cond}",
                v["measure"],
                cond,
                v["mean"],
                v["sd"],
                v["n"],
                v["weight"],
                trace,
                win,
                v["tolerance"],
            )
        )
    return out


def _read_trace(tp: Path, col: str, err) -> pd.DataFrame:
    """A recorded trace's columns x_m and ``col`` as numbers, every one finite, at least
    two rows; else ``err(message)`` (a ConfigError naming the doe's target) is raised
    with the trace's file and line."""
    try:
        trace = pd.read_csv(tp, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        why = "it is empty" if isinstance(exc, pd.errors.EmptyDataError) else str(exc).splitlines()[0]
        raise err(f"trace {tp} is not a readable CSV ({why})") from None
    if "x_m" not in trace or col not in trace:
        raise err(f"trace {tp} needs columns x_m and {col} (it has: {', '.join(trace.columns)})")
    for name in ("x_m", col):
        values = pd.to_numeric(trace[name].str.strip(), errors="coerce")
        bad = ~np.isfinite(values.to_numpy(dtype=float))
        if bad.any():
            i = int(np.argmax(bad))
            raise err(f"trace {tp}:{i + 2}: {name} {trace[name].iloc[i]!r} is not a finite number")
        trace[name] = values
    if len(trace) < 2:
        raise err(f"trace {tp} has {len(trace)} row(s) of data; a trace needs at least two")
    for name in trace.columns.difference(["x_m", col]):  # Fy_N, ...: numbers where they are
        trace[name] = pd.to_numeric(trace[name], errors="coerce")
    return trace


def check_measures(targets: list[Target], raw_t: Any, test: str, path: Path) -> None:
    known = MEASURES_BY_TEST[test]
    for i, t in enumerate(targets):
        if t.measure not in known:
            raise doe_error(
                f"'{t.measure}' is not a measure of a {test} test"
                + did_you_mean(t.measure, known)
                + f"; measures: {', '.join(known)}",
                raw_t[i],
                f"targets[{i}].measure",
                path,
                "measure",
            )


def check_fill_weighed(targets: list[Target], raw_t: Any, case: Case, path: Path) -> None:
    """A target on the fill's bulk density needs the deck that weighs it."""
    if case.test != "angle_of_repose" or case["cylinder"]["weigh_fill"]:
        return
    for i, t in enumerate(targets):
        if t.measure.startswith("fill_"):
            raise doe_error(
                f"'{t.measure}' is only measured with cylinder.weigh_fill: true in the case "
                "(or --set cylinder.weigh_fill=true)",
                raw_t[i],
                f"targets[{i}].measure",
                path,
                "measure",
            )
