"""Geometry: triangle meshes with STL input/output (:mod:`.mesh`) and the parametric
tools built from the papers' dimensions (:mod:`.tools`)."""

from calib.geometry.mesh import (
    MAX_EXTENT_M,
    Mesh,
    box,
    check_fits,
    load_stl,
    placed_as_tool,
    scale_hint,
    write_stl,
)
from calib.geometry.tools import (
    RIPPER_FAMILIES,
    TINE_REF_WING_LENGTH_M,
    TINE_WINGS_DEG,
    box_tool,
    inclined_blade,
    katinas_elements,
    katinas_projected_area_m2,
    lifting_cylinder,
    mouldboard,
    ripper,
    ripper_element,
    tine,
)

__all__ = [
    "MAX_EXTENT_M",
    "RIPPER_FAMILIES",
    "TINE_REF_WING_LENGTH_M",
    "TINE_WINGS_DEG",
    "Mesh",
    "box",
    "box_tool",
    "check_fits",
    "inclined_blade",
    "katinas_elements",
    "katinas_projected_area_m2",
    "lifting_cylinder",
    "load_stl",
    "scale_hint",
    "mouldboard",
    "placed_as_tool",
    "ripper",
    "ripper_element",
    "tine",
    "write_stl",
]
