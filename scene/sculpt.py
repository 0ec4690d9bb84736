"""Sculpting a planet: adding stamps and strokes to its edits, removing them, and showing the result.

Every change goes through change_edits(), which validates the whole new list against the planet's
settings before storing anything (a bad stamp raises ValueError and the planet keeps its edits), then
has the planet regenerate: synchronously in background mode and for scripts that ask, on the next
live tick in the interface. Only the chunks the changed edits reach are rebuilt (schedule/stream.py).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core.edits import COLUMN, Edits, make_edit, stroke_stamps
from ..properties.edits import OP_ITEMS, store_edits, stored_edits, stored_strokes


def planet_point(planet_obj, world_point) -> tuple[float, float, float]:
    """A world-space point in the planet's own space, where edits live."""
    local = planet_obj.matrix_world.inverted() @ world_point
    return (float(local.x), float(local.y), float(local.z))


def planet_length(planet_obj, world_length: float) -> float:
    """A world-space length in planet units (the Empty's mean scale)."""
    scale = planet_obj.matrix_world.to_scale()
    mean = (abs(scale.x) * abs(scale.y) * abs(scale.z)) ** (1.0 / 3.0)
    return world_length / mean if mean > 0 else world_length


def change_edits(planet_obj, edits: Edits, strokes, scene=None, show: bool = True) -> Edits:
    """Store a new edit list for the planet, validated first; with show, regenerate what it changes
    (synchronously when `scene` is given, else on the next live tick)."""
    props = planet_obj.planet
    planet, _ = props.to_settings()  # the current settings must be valid before anything changes
    replace(planet, edits=edits)  # ValueError (a radius beyond the planet) before anything is stored
    store_edits(props, edits, strokes)
    if show:
        show_edits(planet_obj, scene)
    return edits


def show_edits(planet_obj, scene=None) -> None:
    if scene is not None:
        from .refresh import refresh_planet

        refresh_planet(planet_obj, scene)  # shows the edit: no auto refresh is due for it
    else:
        from . import live

        live.settings_changed(planet_obj, immediate=True)


def add_stamps(planet_obj, rows, scene=None, new_stroke: bool = True, show: bool = True) -> int:
    """Append edit rows (core.edits.make_edit) to the planet; new_stroke: they begin a stroke of their
    own, else they extend the last one. Returns the planet's edit count."""
    props = planet_obj.planet
    edits = stored_edits(props)
    rows = np.asarray(rows, dtype=np.float64).reshape(-1, len(COLUMN))
    new = edits.appended(rows)
    strokes = stored_strokes(props)
    if not new_stroke and len(strokes):
        strokes = strokes[:-1]
    change_edits(planet_obj, new, np.append(strokes, len(new)), scene, show)
    return len(new)


def stamp(planet_obj, op: str, location, radius: float, strength: float = 1.0, blend: float = 0.0,
          shape: str = "SPHERE", end=None, scene=None, show: bool = True, roughness: float = 0.0) -> int:
    """One stamp at a planet-space location (see core.edits.make_edit); returns the edit count."""
    row = make_edit(op, location, radius, strength, blend, shape, end,
                    planet_radius=float(planet_obj.planet.radius), roughness=roughness)
    return add_stamps(planet_obj, row[None], scene, show=show)


def truncate_edits(planet_obj, count: int, scene=None, show: bool = True) -> None:
    """Keep only the first `count` edits (a cancelled stroke, or clearing them all with 0)."""
    props = planet_obj.planet
    edits = stored_edits(props)
    if count >= len(edits):
        return
    change_edits(planet_obj, edits.head(count), stored_strokes(props), scene, show)


def stroke_summaries(planet_obj, last: int = 5) -> list[str]:
    """One line per stroke for the panel, the newest first: what it did and how many stamps."""
    props = planet_obj.planet
    edits, strokes = stored_edits(props), stored_strokes(props)
    names = {i: item[1] for i, item in enumerate(OP_ITEMS)}  # as the panel's Mode buttons say
    lines, start = [], 0
    bounds = []
    for end in strokes.tolist():
        bounds.append((start, end))
        start = end
    if start < len(edits):
        bounds.append((start, len(edits)))
    for number, (a, b) in reversed(list(enumerate(bounds, 1))[-last:]):
        ops = edits.array[a:b, COLUMN["op"]]
        kind = names.get(int(ops[0]), "Edit") if len(ops) and (ops == ops[0]).all() else "Mixed"
        radius = float(edits.array[a:b, COLUMN["radius"]].max())
        lines.append(f"{number}. {kind}: {b - a} stamp{'s' * (b - a != 1)}, radius {radius:.3g}")
    return lines


class Stroke:
    """A brush stroke in progress: surface points in, stamps out at the brush's spacing, added to the
    planet as one stroke. cancel() takes the whole stroke back. The modal operator feeds it hits."""

    def __init__(self, planet_obj, op: str, radius: float, strength: float, blend: float, spacing: float,
                 shape: str = "SPHERE", roughness: float = 0.0):
        make_edit(op, (0.0, 0.0, 0.0), radius, strength, blend, shape,
                  planet_radius=float(planet_obj.planet.radius), roughness=roughness)  # bad settings fail first
        self.roughness = roughness
        self.planet_obj = planet_obj
        self.op, self.shape = op, shape
        self.radius, self.strength, self.blend = radius, strength, blend
        self.spacing = max(spacing * radius, 1e-6)
        self.start_count = len(stored_edits(planet_obj.planet))
        self.last_point = None
        self.carried = None  # length walked since the last stamp (core.edits.stroke_stamps)
        self.stamps = 0

    def add_point(self, point, scene=None, show: bool = True) -> int:
        """Extend the stroke to a planet-space surface point; returns how many stamps it added."""
        point = tuple(float(c) for c in point)
        if not all(map(math.isfinite, point)):
            return 0
        points = [point] if self.last_point is None else [self.last_point, point]
        centres, self.carried = stroke_stamps(points, self.spacing, self.carried)
        self.last_point = point
        if not centres:
            return 0
        rows = [make_edit(self.op, c, self.radius, self.strength, self.blend, self.shape, roughness=self.roughness)
                for c in centres]
        add_stamps(self.planet_obj, rows, scene, new_stroke=self.stamps == 0, show=show)
        self.stamps += len(centres)
        return len(centres)

    def cancel(self, scene=None) -> None:
        """Take the stroke back: the planet's edits are those it had before the stroke."""
        truncate_edits(self.planet_obj, self.start_count, scene)
        self.stamps = 0
