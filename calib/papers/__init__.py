"""Side-by-side comparisons of this project's campaigns with the three papers' tables.

Each paper's module reads finished campaign folders (their stores) and the paper's
transcribed tables (``cases/<paper>/paper.yaml``) and returns Markdown: the paper's numbers
beside ours, table by table, with the differences stated in plain words. Each builds its
numbers first as a dict (``<paper>_data``, written as comparison.json) and its Markdown
from that dict (``<paper>_markdown``), so the two never disagree.
"""

from __future__ import annotations

from pathlib import Path

from calib.errors import CalibError, with_article
from calib.papers.common import paper
from calib.papers.katinas2025 import (
    katinas2025,
    katinas2025_data,
    katinas2025_markdown,
    katinas2025_plot,
    katinas2025_table3_plot,
)
from calib.papers.kure2021 import (
    kure2021,
    kure2021_data,
    kure2021_markdown,
    kure2021_plot,
    kure2021_table4_plot,
)
from calib.papers.provenance import sources, sources_markdown
from calib.papers.ucgul2020 import (
    ucgul2020,
    ucgul2020_data,
    ucgul2020_furrow_plot,
    ucgul2020_furrows_plot,
    ucgul2020_markdown,
    ucgul2020_plot,
)
from calib.store import STORE_FILE, Store

__all__ = [
    "paper",
    "katinas2025",
    "katinas2025_data",
    "katinas2025_markdown",
    "katinas2025_plot",
    "katinas2025_table3_plot",
    "kure2021",
    "kure2021_data",
    "kure2021_markdown",
    "kure2021_plot",
    "kure2021_table4_plot",
    "ucgul2020",
    "ucgul2020_data",
    "ucgul2020_furrow_plot",
    "ucgul2020_furrows_plot",
    "ucgul2020_markdown",
    "ucgul2020_plot",
    "write",
]


# each paper's campaign folders in the order its flow runs them: (what it is, its test,
# the names of the shipped campaigns that fill it, from their doe.yaml's name:)
FLOW_CAMPAIGNS: dict[str, tuple[tuple[str, str, tuple[str, ...]], ...]] = {
    "kure2021": (
        ("the wing-0 calibration", "sandbin", ("kure2021",)),
        ("the Table 3 replay", "sandbin", ("kure2021-table3",)),
    ),
    "katinas2025": (
        ("the angle-of-repose calibration", "angle_of_repose", ("katinas2025-aor",)),
        ("the sand bin", "sandbin", ("katinas2025-sandbin",)),
        (
            "the angle-of-repose check",
            "angle_of_repose",
            ("katinas2025-aor-check", "katinas2025-aor-paper-check"),
        ),
    ),
    "ucgul2020": (
        # ucgul2020 is the restitution-yield calibration (doe_e_Y.yaml), before the Y-rolling one
        ("the test-11 calibration and validation", "plough", ("ucgul2020-y-rolling", "ucgul2020")),
        ("the body test", "plough", ("ucgul2020-body",)),
    ),
}


def check_flow_folders(name: str, folders: list[Path]) -> None:
    """The folders a paper's comparison is given are its flow's campaigns, in order: a
    store of another test (an angle-of-repose campaign given for kure2021's calibration),
    a campaign that fills another place of the flow (the Table 3 replay given first), or
    one folder twice would make a comparison of the wrong runs. A campaign of a name the
    flow does not ship (a user's variant) is taken where its test fits. A folder without
    a store is left to the paper's reader, which says what to run."""
    flow = FLOW_CAMPAIGNS[name]
    order = "; ".join(f"{i + 1}. {what}" for i, (what, _, _) in enumerate(flow))
    if len(folders) > len(flow):
        raise CalibError(f"{name} takes at most {len(flow)} campaign folders, in this order: {order}")
    seen: dict[Path, int] = {}
    for i, folder in enumerate(folders):
        if (first := seen.setdefault(Path(folder).resolve(), i)) != i:
            raise CalibError(
                f"{folder}: is given twice (folders {first + 1} and {i + 1}); the order is: {order}"
            )
    for i, (folder, (what, test, names)) in enumerate(zip(folders, flow, strict=False)):
        db = Path(folder) / STORE_FILE
        if not db.is_file():
            continue
        st = Store(db, readonly=True)
        stored = (st.get_meta("case") or {}).get("test")
        if stored and stored != test:
            raise CalibError(
                f"{folder}: holds {with_article(stored)} campaign, but {name}'s folder {i + 1} is {what} "
                f"({with_article(test)} campaign); the order is: {order}"
            )
        campaign = (st.get_meta("doe") or {}).get("name")
        elsewhere = [j for j, (_, _, ns) in enumerate(flow) if campaign in ns and j != i]
        if campaign not in names and elsewhere:
            j = elsewhere[0]
            raise CalibError(
                f"{folder}: holds campaign {campaign}, {flow[j][0]} (folder {j + 1}), but {name}'s "
                f"folder {i + 1} is {what} (campaign {' or '.join(names)}); the order is: {order}"
            )


def write(name: str, folders: list[Path], out: Path) -> Path:
    """The comparison as Markdown at ``out``, ``out`` with .json (the same numbers) and
    the PNGs the Markdown links (each named after ``out``)."""
    import json

    if name not in FLOW_CAMPAIGNS:
        raise CalibError(f"unknown paper '{name}'; known: {', '.join(FLOW_CAMPAIGNS)}")
    if out.is_dir():
        raise CalibError(
            f"{out}: is a folder; give the Markdown file's path, e.g. {out / f'{name}_comparison.md'}"
        )
    if out.suffix != ".md":  # its .json and PNGs are named after it: x.json would lose one
        raise CalibError(
            f"{out}: the comparison is Markdown, written beside its numbers ({out.stem}.json) and "
            f"pictures: give a .md file, e.g. {out.with_suffix('.md')}"
        )
    check_flow_folders(name, folders)
    out.parent.mkdir(parents=True, exist_ok=True)

    def png(suffix: str) -> Path:
        return out.with_name(f"{out.stem}_{suffix}.png")

    if name == "kure2021":
        data = kure2021_data(*folders)
        text = kure2021_markdown(data, folders[0])
        pngs = [
            (kure2021_plot(data, png("table3")), "Table 3: paper against calib"),
            (kure2021_table4_plot(data, png("table4")), "Table 4: the wings, measured, paper and calib"),
        ]
    elif name == "katinas2025":
        data = katinas2025_data(*folders)
        text = katinas2025_markdown(data, folders[1] if len(folders) > 1 else None)
        pngs = [
            (katinas2025_plot(folders[0], png("pile")), "The piles at the calibrated point"),
            (katinas2025_table3_plot(data, png("table3")), "Table 3: draught per element"),
        ]
    else:
        data = ucgul2020_data(*folders)
        text = ucgul2020_markdown(data)
        pngs = [
            (ucgul2020_plot(data, png("tests")), "Tests 1-11: draught and furrow area"),
            (ucgul2020_furrow_plot(folders[0], png("furrow11")), "The furrow of test 11"),
            (ucgul2020_furrows_plot(folders[0], png("furrows")), "Every test's furrow at the chosen point"),
        ]
    text += "".join(f"\n![{caption}]({p.name})\n" for p, caption in pngs if p is not None)
    data["sources"] = rows = sources(folders)
    text += sources_markdown(name, rows, out)
    out.with_suffix(".json").write_text(json.dumps(data, indent=1, default=str))
    out.write_text(text)
    return out
