"""LIGGGHTS input decks from ``string.Template`` files.

Templates live in ``templates/`` (shipped inside the package as ``calib/templates``).
They use ``@{name}`` placeholders: a :class:`string.Template` with ``@`` as delimiter,
because ``$`` and ``${...}`` belong to LIGGGHTS's own variables. Shared pieces
(header, contact model, walls, fill, monitor, finish) are rendered once and spliced
into the three test templates: ``aor.in``, ``bin_fill.in`` and ``tool_pass.in``.

A :class:`Deck` is everything one LIGGGHTS run needs: the deck text, the mesh files
and what it expects (atom count, markers). Rendering is deterministic: the same case
gives byte-identical decks and meshes, so a run's identity is the hash of its inputs.
"""

from calib.decks.aor import aor_deck
from calib.decks.base import (
    MAX_VTK_FRAMES,
    PARTICLE_STEPS_PER_S,
    TIMEOUT_FACTOR,
    Deck,
    annotate_time_step,
    comment_text,
    deck_timeout_s,
    estimated_s,
    prime_seeds,
    render_template,
    vtk_frames,
)
from calib.decks.bin import (
    BED_RESTART,
    bin_box,
    fill_deck,
    pass_deck,
    steady_window,
    tool_footprint_m,
    tool_mesh,
)
from calib.decks.probe import PROBE_PAIRS, probe_deck, probe_pairs

__all__ = [
    "BED_RESTART",
    "PARTICLE_STEPS_PER_S",
    "TIMEOUT_FACTOR",
    "deck_timeout_s",
    "estimated_s",
    "PROBE_PAIRS",
    "Deck",
    "annotate_time_step",
    "aor_deck",
    "bin_box",
    "comment_text",
    "fill_deck",
    "pass_deck",
    "prime_seeds",
    "probe_deck",
    "probe_pairs",
    "render_template",
    "vtk_frames",
    "MAX_VTK_FRAMES",
    "steady_window",
    "tool_footprint_m",
    "tool_mesh",
]
