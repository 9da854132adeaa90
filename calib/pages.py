"""Pieces of calib's self-contained HTML pages (report.html, diagnosis.html): PNGs
inlined as data URIs, tables, axis labels with units."""

from __future__ import annotations

import base64
import html
import io
import math
from pathlib import Path
from typing import Any

import pandas as pd

UNITS = {"_N_per_m": "N/m", "_N": "N", "_deg": "deg", "_J": "J", "_mm2": "mm²", "_m": "m", "_kg_m3": "kg/m³"}


def png(fig: Any, path: Path) -> str:
    """Save a matplotlib figure to ``path`` and return it as an inline <img>."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    data = buf.getvalue()
    path.write_bytes(data)
    return f'<img alt="{path.stem}" src="data:image/png;base64,{base64.b64encode(data).decode()}">'


def fmt(v: Any) -> str:
    """A table cell: floats to 4 significant figures (NaN empty), text escaped."""
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


def table(df: pd.DataFrame, raw: tuple[str, ...] = ()) -> str:
    """An HTML table; the columns in ``raw`` hold HTML made by calib (links), the rest
    is escaped."""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in df.columns)
    is_raw = [c in raw for c in df.columns]
    body = "".join(
        "<tr>" + "".join(f"<td>{v if r else fmt(v)}</td>" for v, r in zip(row, is_raw, strict=True)) + "</tr>"
        for row in df.itertuples(index=False)
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def with_unit(measure: str) -> str:
    """'draught_N' -> 'draught (N)': the unit from the name's suffix."""
    for suffix, unit in UNITS.items():
        if measure.endswith(suffix):
            return f"{measure[: -len(suffix)].replace('_', ' ')} ({unit})"
    return measure.replace("_", " ")
