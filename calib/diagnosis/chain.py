"""The measurement chain between the soil and the recorded numbers: load-cell lag, zero
offset and gain. Pure functions of a force trace (columns t_s, x_m, Fx_N[, Fz_N])."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.signal import lfilter

FORCE_COLUMNS = ("Fx_N", "Fz_N")


def lagged(trace: pd.DataFrame, tau_s: float) -> pd.DataFrame:
    """First-order sensor response y' = (F - y) / tau (s), starting from rest.

    Exact for piecewise-constant input at a constant sample interval (the median one
    is used; ``fix print`` samples at a fixed step count)."""
    out = trace.copy()
    t = trace.t_s.to_numpy()
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    a = float(np.exp(-dt / tau_s)) if dt > 0 else 0.0
    for col in FORCE_COLUMNS:
        if col in trace:
            f = trace[col].to_numpy(dtype=float)
            y = lfilter([1.0 - a], [1.0, -a], f)
            y[0] = 0.0  # the sensor starts from rest
            out[col] = y
    return out


def offset(trace: pd.DataFrame, dx_N: float, dz_N: float = 0.0) -> pd.DataFrame:
    """A zero offset (N) added to the draught and vertical channels."""
    out = trace.copy()
    out["Fx_N"] = out["Fx_N"] + dx_N
    if "Fz_N" in out:
        out["Fz_N"] = out["Fz_N"] + dz_N
    return out


def gain(trace: pd.DataFrame, g: float) -> pd.DataFrame:
    """A scale error: every force channel reads g times the true force."""
    out = trace.copy()
    for col in FORCE_COLUMNS:
        if col in out:
            out[col] = out[col] * g
    return out


def with_approach(trace: pd.DataFrame, x_from_m: float, speed_m_s: float, samples: int) -> pd.DataFrame:
    """The trace with ``samples`` zero-force samples prepended at x in [x_from_m, 0):
    the stretch before the tool touches the bed, where the true force is zero. A
    simulated pass starts at the bed, so this is how it gets the recordings' approach
    phase (a chain effect then shows there as it does in the lab)."""
    if samples <= 0 or x_from_m >= 0:
        return trace
    x = np.linspace(x_from_m, 0.0, samples, endpoint=False)
    pre = pd.DataFrame({"x_m": x, "t_s": x / speed_m_s})
    for col in FORCE_COLUMNS:
        if col in trace:
            pre[col] = 0.0
    t0 = float(trace.t_s.iloc[0]) if len(trace) else 0.0
    body = trace.assign(t_s=trace.t_s - t0)
    return pd.concat([pre, body[[c for c in pre.columns if c in body]]], ignore_index=True)


def apply(trace: pd.DataFrame, params: dict[str, float]) -> pd.DataFrame:
    """Apply the chain parameters present in ``params`` in the order a real chain has
    them: the sensor's lag, then its gain, then the amplifier's zero offset."""
    if "tau_s" in params:
        trace = lagged(trace, params["tau_s"])
    if "gain" in params:
        trace = gain(trace, params["gain"])
    if "offset_Fx_N" in params or "offset_Fz_N" in params:
        trace = offset(trace, params.get("offset_Fx_N", 0.0), params.get("offset_Fz_N", 0.0))
    return trace
