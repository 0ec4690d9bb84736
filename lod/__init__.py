"""Ring level of detail: which chunks to show around a viewer, and how to switch plans without holes.

Pure python + numpy; never imports bpy, bmesh or mathutils.
"""

from .cubes import LevelCube, centre_position, chunk_edge, level_cubes, snap_centre, snap_step, whole_planet_level
from .diff import (
    Diff,
    diff,
    droppable,
    nearest_first,
    overlap_index_pairs,
    overlap_pairs,
    overlapping,
    replacements,
)
from .hysteresis import Planner, replan_margin
from .planner import plan, plan_at
from .transitions import face_bit, transition_masks

__all__ = [
    "Diff",
    "LevelCube",
    "Planner",
    "centre_position",
    "chunk_edge",
    "diff",
    "face_bit",
    "droppable",
    "level_cubes",
    "whole_planet_level",
    "nearest_first",
    "overlap_index_pairs",
    "overlap_pairs",
    "overlapping",
    "plan",
    "plan_at",
    "replan_margin",
    "replacements",
    "snap_centre",
    "snap_step",
    "transition_masks",
]
