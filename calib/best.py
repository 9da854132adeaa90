"""What a campaign concluded: written at its end (best.yaml, best_case.yaml, runs.csv) and
read back for the next step (``--params-from``).

A campaign writes its conclusion to ``best.yaml`` (``parameters:``) and keeps the point in
its store (meta ``best_point``); a store copied from ``results/`` without its folder still
carries the second, so the next step can start from it without rerunning the campaign.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from calib.config.located import load_yaml, read_text_file
from calib.errors import CalibError
from calib.jsonable import plain, significant
from calib.optimisers import Declaration, declaration_state, out_of_reach_text
from calib.store import STORE_FILE, Store

if TYPE_CHECKING:
    from calib.doe import Doe


def calibrated_parameters(path: str | Path) -> dict[str, Any]:
    """The calibrated parameters (case names or aliases → values) of an earlier campaign.

    ``path``: a best.yaml, or a campaign folder (its best.yaml, else the point its store
    concluded with). Raises CalibError naming the file when there is nothing to read; a
    point that was not declared, or declared without a test on fresh seeds, is handed on
    with a warning that says so (an estimate, not a calibration)."""
    path = Path(path)
    if path.is_dir() and not (path / "best.yaml").is_file() and (path / STORE_FILE).is_file():
        st = Store(path / STORE_FILE, readonly=True)
        point = st.get_meta("best_point")
        if not isinstance(point, dict):
            raise CalibError(f"{path}: its campaign has not concluded (no best point in its store yet)")
        d = st.get_meta("declared")
        _warn_if_unverified(path, d is not None, (d or {}).get("verified", True), None)
        return _handed_on(point, path)
    path = path / "best.yaml" if path.is_dir() else path
    if not path.is_file():
        raise CalibError(f"{path}: no such best.yaml (run the earlier campaign first)")
    # the case files' reader: a key given twice is an error, 1e3 a number (a hand-edited
    # best.yaml is a user's file like any other)
    best = load_yaml(path)
    if isinstance(best, dict) and "campaign" in best and "parameters" not in best:
        # written by a campaign that ended without a point: every run failed, or none ran
        raise CalibError(
            f"{path}: campaign {best['campaign']} reached no best point (no completed run); "
            f"'calib status {path.parent}' shows its runs"
        )
    params = best.get("parameters") if isinstance(best, dict) else None
    if not isinstance(params, dict):
        raise CalibError(f"{path}: no 'parameters:' mapping; is it a best.yaml written by calib run?")
    if "declared" in best:  # a best.yaml written by hand states nothing of it
        _warn_if_unverified(
            path, bool(best["declared"]), bool(best.get("verified", True)), best.get("out_of_reach")
        )
    return _handed_on(dict(params), path)


def _warn_if_unverified(path: Path, declared: bool, verified: bool, reach: str | None) -> None:
    """A warning for a point handed on that no equivalence test on fresh seeds backs."""
    if declared and verified:
        return
    why = (
        declaration_state(False)
        if declared
        else "not declared" + (f" ({reach})" if reach else " within its campaign's budget")
    )
    warnings.warn(
        f"{path}: its point is {why}: an estimate, not a calibration; verify it (a doe with fresh "
        "seeds at it) before building on it",
        stacklevel=3,
    )


def _source_case(path: Path) -> dict[str, Any] | None:
    """The case an earlier campaign ran (``path`` its folder or best.yaml): its store's,
    else its best_case.yaml; None when neither is there or can be read."""
    folder = path if path.is_dir() else path.parent
    if (folder / STORE_FILE).is_file():
        return Store(folder / STORE_FILE, readonly=True).get_meta("case")
    try:
        return yaml.safe_load(read_text_file(folder / "best_case.yaml"))
    except (OSError, CalibError, yaml.YAMLError):  # only a note rests on it
        return None


#: what a calibrated point is bound to: DEM friction and rolling resistance calibrated on
#: one sphere size, density or contact law need not hold on another
_SCALE_KEYS = (
    ("particles", "radius_m"),
    ("particles", "density_kg_m3"),
    ("contact", "law"),
)


def handed_on_mismatch(path: str | Path, cases: list[dict[str, Any]]) -> str | None:
    """Where the campaign that ``--params-from`` reads (``path``) ran other particles or
    another contact law than ``cases`` (the doe's, one per condition) do: a note of what
    differs (katinas2025 hands its 8 mm pile's point to 5 mm spheres on purpose, to see
    whether it holds; a wrong folder shows here too); None if alike or unknown."""
    source = _source_case(Path(path))
    if not isinstance(source, dict):
        return None
    differ = []
    for section, key in _SCALE_KEYS:
        was = (source.get(section) or {}).get(key)
        now = sorted({str(c[section][key]) for c in cases if c.get(section, {}).get(key) != was})
        if was is not None and now:
            differ.append(f"{section}.{key} {was} there, {' and '.join(now)} here")
    if not differ:
        return None
    return (
        f"{path} calibrated its point on other particles or another law ({'; '.join(differ)}): "
        "a point calibrated at one scale need not hold at another"
    )


def _handed_on(params: dict[str, Any], path: Path) -> dict[str, Any]:
    """An empty point (a campaign that searched nothing, e.g. a table of fixed runs)
    hands nothing on: fixing it would silently change nothing."""
    if not params:
        raise CalibError(
            f"{path}: its campaign searched no parameter, so it has none to hand on; give the folder "
            "(or best.yaml) of the campaign that calibrated them"
        )
    return params


def write_best(
    store: Store,
    doe: Doe,
    out: Path,
    point: dict[str, Any] | None,
    declared: Declaration | None,
    reach: dict[str, Any] | None = None,
) -> Path:
    """A campaign's outcome in ``out``: best.yaml (the point, whether and how it was
    declared, its last verification), best_case.yaml at a point, and runs.csv (every run)."""
    payload: dict[str, Any] = {"campaign": doe.name, "declared": declared is not None}
    if point is not None:
        payload["parameters"] = {k: v for k, v in point.items()}
    if reach:
        payload["out_of_reach"] = out_of_reach_text(reach)
    if declared is not None:
        payload["runs_to_declaration"] = declared.runs_used
        payload["verified"] = declared.verified  # by an equivalence test on fresh seeds
        payload["note"] = declared.note
        # said with the verdict: the test takes each target's mean as exact
        material = ((doe.optimiser.get("settings") or {}).get("equivalent_to")) == "material"
        payload["equivalent_to"] = (
            (
                "the material's mean: each target's own standard error (sd / sqrt(n) of the lab's tests) "
                "is in the test (a Welch interval; optimiser.settings.equivalent_to: material)"
                if material
                else "the targets' means as given; their own standard error (sd / sqrt(n) of the lab's "
                "tests) is not part of the test, so this is equivalence to the reported numbers, not to "
                "the material (optimiser.settings.equivalent_to: material folds it in)"
            )
            if declared.verified
            else "nothing: no equivalence test on fresh seeds was made (" + declared.note + ")"
        )
        payload["predicted"] = {k: {"mean": v[0], "sd": v[1]} for k, v in declared.predicted.items()}
        if declared.uncertainty:
            payload["plausible_range"] = {k: list(v) for k, v in declared.uncertainty.items()}
    last = (store.get_meta("verifications") or [None])[-1]
    if last:
        payload["verification"] = verification_text(last)
    path = out / "best.yaml"
    path.write_text(yaml.safe_dump(plain(payload), sort_keys=False))
    if point is not None:
        _write_best_case(doe, out, point)
    store.table().to_csv(out / "runs.csv", index=False)
    return path


def _write_best_case(doe: Doe, out: Path, point: dict[str, Any]) -> Path:
    """best_case.yaml: the case of the first fitting condition at ``point``, every
    value resolved (fixed, calibrated and defaults), 4 significant figures; a material
    card that ``calib simulate best_case.yaml`` runs as it stands."""
    condition = next(iter(doe.conditions))
    case = doe.case_for(condition, point, 1)
    data = significant(case.data, 4)
    if data["tool"]["file"]:
        data["tool"]["file"] = str((case.base_dir / Path(data["tool"]["file"]).expanduser()).resolve())
    calibrated = ", ".join(f"{k} = {significant(v, 4)}" for k, v in point.items())
    # the provenance stays inside its comment lines, whatever the doe's name holds
    head = "".join(
        "# " + " ".join(line.split()) + "\n"
        for line in (
            f"calibrated by campaign {doe.name} ({doe.source}), condition {condition}",
            f"calibrated: {calibrated}",
        )
    )
    path = out / "best_case.yaml"
    path.write_text(head + yaml.safe_dump(plain(data), sort_keys=False))
    return path


def declaration_json(d: Declaration) -> dict[str, Any]:
    return {
        "point": d.point,
        "predicted": d.predicted,
        "runs_used": d.runs_used,
        "note": d.note,
        "uncertainty": d.uncertainty,
        "verified": d.verified,
    }


def verification_text(v: dict[str, Any]) -> str:
    """One equivalence test in words: its verdict, the seeds, each target's interval
    against its margin, and how many seeds would settle an undecided one."""
    parts = []
    for name, d in v.get("targets", {}).items():
        if "ci90" not in d:
            parts.append(f"{name}: {d.get('n', 0)} usable seed(s), margin +-{d['margin']:.3g}")
            continue
        lo, hi = d["ci90"]
        need = (
            f"; about {d['seeds_needed']} seeds would settle it"
            if d.get("seeds_needed") and v["verdict"] == "undecided"
            else ""
        )
        seeds = (
            f", the seeds alone {d['seeds_mean_minus_target']:+.3g}"
            if v.get("evidence") == "model" and "seeds_mean_minus_target" in d
            else ""
        )
        parts.append(
            f"{name}: sim - target {d['mean_minus_target']:+.3g}, 90 % CI [{lo:+.3g}, {hi:+.3g}] against "
            f"+-{d['margin']:.3g} (seed sd {d['sd']:.3g}{seeds}){need}"
        )
    source = " (the model's posterior over every run)" if v.get("evidence") == "model" else ""
    return f"{v['verdict']} after {v['seeds']} verification seeds{source}; " + "; ".join(parts)
