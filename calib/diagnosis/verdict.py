"""The diagnosis's verdict as rows: each candidate's share of -2 ln L and BIC, the named
effect or set first, 'unexplained' when a significant residual is left, and the notes a
user needs beside it (a fit at its bound, a runner-up too close to tell apart)."""

from __future__ import annotations

import math
from typing import Any

from calib.diagnosis.locate import Residuals
from calib.diagnosis.rank import (
    Evidence,
    Fit,
    Naming,
    residual_sits,
    separating_measurement,
    what_would_help,
)


def verdict(
    res: Residuals,
    naming: Naming | None,
    ev: Evidence,
    detected: bool,
    bic_margin: float,
    tool_test: bool,
) -> tuple[list[dict[str, Any]], str]:
    """The ranked verdict rows (the named effect or set first, 'unexplained' when a
    significant residual is left, 'none' for the baseline) and the notes beside it.
    ``bic_margin``: a runner-up closer than this in BIC gets a separating-measurement
    note; ``tool_test``: a tool pass (what would help differs from a pile)."""
    d0 = res.deviance()
    none = {
        "effect": "none",
        "score": 0.0,
        "bic": d0,
        "k": 0,
        "share": 0.0,
        "parameters": {},
        "evidence": f"the baseline: -2 ln L {d0:.1f} over {len(res.keys)} features",
    }
    if naming is None:
        return [none], (
            "Residuals are within the scatter: nothing is missing."
            if not detected
            else "A mismatch is located, but no catalogue entry applies to this test."
        )
    rows = [_row(f, d0) for f in naming.singles] + [none]
    chosen = naming.chosen
    if chosen is not None and len(chosen.effects) > 1:
        rows.append(_set_row(chosen, d0, naming))
    rows.sort(key=lambda r: r["bic"])
    notes = _notes(naming, ev, bic_margin)
    if naming.unexplained:
        rows.insert(0, _unexplained_row(naming, ev, tool_test))
    elif chosen is not None:
        top = next(r for r in rows if r["effect"] == "+".join(chosen.effects))
        rows.remove(top)
        rows.insert(0, top)
    return rows, " ".join(notes)


def _notes(naming: Naming, ev: Evidence, bic_margin: float) -> list[str]:
    """What the user should know beside the verdict: the best single fit sits at the
    end of its range, or a runner-up is too close to tell apart (and what would)."""
    notes = []
    chosen = naming.chosen
    best = naming.singles[0] if naming.singles else None
    if best is not None and best.at_bound:
        notes.append(
            f"{best.effects[0]} fits best alone but at the end of its range "
            f"({', '.join(f'{k} = {v:.4g}' for k, v in best.parameters.items())}): that is evidence against it, "
            "or for a second effect, so it is not reported as the model."
        )
    if chosen is not None and len(chosen.effects) == 1 and len(naming.singles) > 1:
        # every rival within the margin, not only the runner-up: when several are, the
        # named one is merely the best of a set the data cannot tell apart
        rivals = [
            f.effects[0]
            for f in naming.singles
            if f.effects != chosen.effects and f.bic - chosen.bic < bic_margin
        ]
        if rivals:
            notes.append(separating_measurement(chosen.effects[0], rivals, ev))
    return notes


def _unexplained_row(naming: Naming, ev: Evidence, tool_test: bool) -> dict[str, Any]:
    """The verdict row when what is left after the best candidate (set) is still
    significant: where the residual sits, what was tried and what would help."""
    chosen = naming.chosen
    sits = residual_sits(ev, chosen)
    tried = ", ".join(f"{'+'.join(f.effects)} {100 * f.share:.0f} %" for f in naming.tried[:6])
    where = "; ".join(f"{s['observable']} {s['phase']} at {s['condition']} (z {s['z']:+.1f})" for s in sits)
    return {
        "effect": "unexplained",
        "score": math.nan,
        "bic": math.nan,
        "k": 0,
        "share": 0.0,
        "parameters": {},
        "where": sits,
        "evidence": (
            f"after {'+'.join(chosen.effects) if chosen else 'no candidate'} the residual is still "
            f"significant (p = {naming.remainder_p:.2g}); it sits in {where}. Tried (share of -2 ln L "
            f"explained): {tried}. What would help: "
            f"{what_would_help(ev, sits, tool_test)}."
        ),
    }


def _row(f: Fit, d0: float) -> dict[str, Any]:
    bound = f" Fitted at the end of its range ({', '.join(f.at_bound)})." if f.at_bound else ""
    return {
        "effect": "+".join(f.effects),
        "score": d0 - f.bic,
        "bic": f.bic,
        "k": f.k,
        "share": f.share,
        "parameters": f.parameters,
        "at_bound": f.at_bound,
        "evidence": f"explains {100 * f.share:.0f} % of -2 ln L with {f.k} parameter(s).{bound}",
    }


def _set_row(f: Fit, d0: float, naming: Naming) -> dict[str, Any]:
    """A named set: each member's share is what the set loses without it."""
    row = _row(f, d0)
    shares = {}
    for e in f.effects:
        rest = [x for x in f.effects if x != e]
        alone = next((t for t in naming.tried if t.effects == rest), None)
        shares[e] = f.share - (alone.share if alone else 0.0)
    row["members"] = {e: {"share": s} for e, s in shares.items()}
    row["evidence"] += (
        " Members' shares: " + ", ".join(f"{e} {100 * s:.0f} %" for e, s in shares.items()) + "."
    )
    return row
