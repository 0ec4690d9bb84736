"""Sculpt edits: an ordered list of shapes that raise, dig or flatten the planet's density. Pure.

An edit is one row of a packed float64 array (EDIT_COLUMNS), in planet space and Blender units, so ten
thousand of them are one array to store, hash and upload, not ten thousand objects. `Edits` is immutable
and hashable by the digest of its bytes: it is part of `PlanetSettings`, keys the density cache per
chunk (with only the edits that touch the chunk) and tells the stream which chunks an edit changed.

What an edit does to the density d at a point (both backends follow this step for step, in float32):

  p       = point - centre                        (exact: from the integer lattice, see records())
  shape   = sphere |p| - r, box (local frame, half-size r), capsule to `end` (radius r), less
            roughness * ROUGH_AMPLITUDE * r * (value noise of p, two octaves, seeded by the centre)
  target  = ADD: smooth_min(d, shape, blend); SUBTRACT: -smooth_min(-d, shape, blend);
            FLATTEN: the plane through the centre across the local up (the shape is a sphere then)
  w       = strength * (1 - smoothstep(fade_start, fade_end, shape))
  d'      = (1 - w) * d + w * target              only inside the edit's box where shape < fade_end;
                                                  elsewhere d, bit for bit

The fade starts where the smooth minimum has become the plain minimum near the surface (1.25 blend),
so it never moves a surface an ADD or SUBTRACT does not reach; FLATTEN fades from the sphere's edge.
The fade is at least FADE_VOXELS voxels wide, so the field stays continuous with no blend at all.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .chunks import chunk_boxes

if TYPE_CHECKING:
    from .chunks import ChunkKey

OPS = ("ADD", "SUBTRACT", "FLATTEN")
SHAPES = ("SPHERE", "BOX", "CAPSULE")
ADD, SUBTRACT, FLATTEN = range(3)
SPHERE, BOX, CAPSULE = range(3)
# One edit per row: what it does, where, and how strongly. end_* is a capsule's second point (the centre
# for other shapes).
EDIT_COLUMNS = ("op", "shape", "x", "y", "z", "end_x", "end_y", "end_z", "radius", "strength", "blend", "roughness")
OLD_EDIT_COLUMNS = 11  # rows stored before roughness: read as smooth (roughness 0)
COLUMN = {name: i for i, name in enumerate(EDIT_COLUMNS)}
FADE_VOXELS = 2.0  # narrowest fade, in level-0 voxels: keeps the field continuous without a blend
SMOOTH_REACH = 1.25  # past blend * this, smooth_min(a, b) equals min(a, b) wherever |a| < blend / 4
# Roughness moves a shape's surface by value noise of the point (two octaves, the second half as strong
# at twice the frequency, so |noise| <= ROUGH_NOISE_REACH), ROUGH_AMPLITUDE radii at roughness 1, over
# cells ROUGH_CELL radii wide: a raise reads as a hill, a dig as a crater with an uneven rim.
ROUGH_AMPLITUDE, ROUGH_CELL = 0.3, 0.45
ROUGH_OCTAVE_GAIN, ROUGH_OCTAVE_SCALE = 0.5, 2.0
ROUGH_NOISE_REACH = 1.0 + ROUGH_OCTAVE_GAIN
ROUGH_SEED_STEP = 0x9E3779B9  # the second octave's seed: the first's, XORed with this


class Edits:
    """An immutable, hashable list of edits (rows of EDIT_COLUMNS)."""

    __slots__ = ("array", "digest", "__dict__")

    def __init__(self, array: np.ndarray | None = None) -> None:
        rows = np.zeros((0, len(EDIT_COLUMNS))) if array is None else np.array(array, dtype=np.float64)
        rows = rows.reshape(-1, len(EDIT_COLUMNS))
        check_rows(rows)
        rows.flags.writeable = False
        self.array = rows
        self.digest = hashlib.blake2b(rows.tobytes(), digest_size=16).hexdigest()

    def __len__(self) -> int:
        return len(self.array)

    def __hash__(self) -> int:
        return hash(self.digest)

    def __eq__(self, other) -> bool:
        return isinstance(other, Edits) and other.digest == self.digest

    def __repr__(self) -> str:
        return f"Edits({len(self)} edits, {self.digest[:8]})"

    def __reduce__(self):
        return Edits, (np.array(self.array),)

    def appended(self, rows: np.ndarray) -> Edits:
        rows = np.asarray(rows, dtype=np.float64).reshape(-1, len(EDIT_COLUMNS))
        return Edits(np.concatenate([self.array, rows]))

    def head(self, count: int) -> Edits:
        """The first `count` edits (undoing the rest)."""
        return Edits(self.array[:max(0, count)])

    def bounds_for(self, voxel_size: float) -> tuple[np.ndarray, np.ndarray]:
        """The boxes at a voxel size (the fade's narrowest width is in voxels)."""
        cache = self.__dict__.setdefault("_bounds", {})
        if voxel_size not in cache:
            cache[voxel_size] = edit_bounds(self.array, voxel_size)
        return cache[voxel_size]

    def records(self, voxel_size: float) -> dict[str, np.ndarray]:
        """edit_records() at a voxel size, made once."""
        cache = self.__dict__.setdefault("_records", {})
        if voxel_size not in cache:
            cache[voxel_size] = edit_records(self, voxel_size)
        return cache[voxel_size]

    @property
    def max_radius(self) -> float:
        return float(self.array[:, COLUMN["radius"]].max()) if len(self) else 0.0




def check_rows(rows: np.ndarray) -> None:
    """Raise ValueError, naming the field as the Edits panel labels it, for a row no backend can apply."""
    if not len(rows):
        return
    bad = ~np.isfinite(rows).all(axis=1)
    if bad.any():
        raise ValueError(f"Stamp location must be finite (edit {int(np.flatnonzero(bad)[0]) + 1} is not)")
    for name, choices in (("op", OPS), ("shape", SHAPES)):
        column = rows[:, COLUMN[name]]
        if ((column != np.round(column)) | (column < 0) | (column >= len(choices))).any():
            raise ValueError(f"Stamp {'mode' if name == 'op' else 'shape'} must be one of {', '.join(choices)}")
    if (rows[:, COLUMN["radius"]] <= 0).any():
        raise ValueError("Stamp radius must be > 0")
    strength = rows[:, COLUMN["strength"]]
    if ((strength <= 0) | (strength > 1)).any():
        raise ValueError("Stamp strength must be in (0, 1]")
    if (rows[:, COLUMN["blend"]] < 0).any():
        raise ValueError("Stamp blend must be >= 0")
    roughness = rows[:, COLUMN["roughness"]]
    if ((roughness < 0) | (roughness > 1)).any():
        raise ValueError("Stamp roughness must be in [0, 1]")


NO_EDITS = Edits()


def make_edit(op: str, centre: Sequence[float], radius: float, strength: float = 1.0, blend: float = 0.0,
              shape: str = "SPHERE", end: Sequence[float] | None = None,
              planet_radius: float | None = None, roughness: float = 0.0) -> np.ndarray:
    """One edit row, validated: a ValueError names the field as the panel labels it and adds nothing."""
    if op not in OPS:
        raise ValueError(f"Stamp mode must be one of {', '.join(OPS)}, got {op!r}")
    if shape not in SHAPES:
        raise ValueError(f"Stamp shape must be one of {', '.join(SHAPES)}, got {shape!r}")
    if op == "FLATTEN" and shape != "SPHERE":
        raise ValueError("Flatten works on a sphere: Stamp shape must be SPHERE")
    centre = tuple(float(c) for c in centre)
    end = centre if end is None else tuple(float(c) for c in end)
    if len(centre) != 3 or len(end) != 3 or not all(map(math.isfinite, centre + end)):
        raise ValueError(f"Stamp location must be three finite numbers, got {centre}")
    for name, value in (("radius", radius), ("strength", strength), ("blend", blend), ("roughness", roughness)):
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"Stamp {name} must be a finite number, got {value!r}")
    if planet_radius is not None and radius > planet_radius:
        raise ValueError(f"Stamp radius {radius:g} is beyond the planet: at most the planet's radius "
                         f"{planet_radius:g}")
    row = np.array([[OPS.index(op), SHAPES.index(shape), *centre, *end, radius, strength, blend, roughness]])
    check_rows(row)
    return row[0]


def local_frames(centres: np.ndarray) -> np.ndarray:
    """float64 [n, 3, 3]: rows u, v, up, the frame a box is aligned to and a flatten's plane normal
    (up is the direction from the planet's centre; a point at the centre gets +z)."""
    r = np.linalg.norm(centres, axis=1, keepdims=True)
    up = np.where(r > 0, centres / np.where(r > 0, r, 1.0), [0.0, 0.0, 1.0])
    ref = np.where((np.abs(up[:, 2]) < 0.9)[:, None], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    u = np.cross(ref, up)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(up, u)
    return np.stack([u, v, up], axis=1)


def fades(rows: np.ndarray, voxel_size: float) -> tuple[np.ndarray, np.ndarray]:
    """(fade_start, fade_end) float64 [...]: the shape distances where edits (rows [..., columns]) start
    and stop fading."""
    blend = rows[..., COLUMN["blend"]]
    start = np.where(rows[..., COLUMN["op"]] == FLATTEN, 0.0, SMOOTH_REACH * blend)
    return start, start + np.maximum(blend, FADE_VOXELS * voxel_size)


def rough_amplitude(rows: np.ndarray) -> np.ndarray:
    """How far (Blender units) roughness moves edits' surfaces at one unit of noise."""
    return rows[..., COLUMN["roughness"]] * ROUGH_AMPLITUDE * rows[..., COLUMN["radius"]]


def shape_reach(rows: np.ndarray) -> np.ndarray:
    """How far from its core (the centre, or a capsule's segment) an edit's shape can reach."""
    radius = rows[..., COLUMN["radius"]]
    return (np.where(rows[..., COLUMN["shape"]] == BOX, radius * math.sqrt(3.0), radius)
            + rough_amplitude(rows) * ROUGH_NOISE_REACH)


def edit_bounds(rows: np.ndarray, voxel_size: float) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) float64 [n, 3]: the box outside which an edit leaves the density as it was."""
    centre = rows[:, 2:5]
    end = rows[:, 5:8]
    reach = shape_reach(rows) + fades(rows, voxel_size)[1] + 1e-6 * (1.0 + np.abs(centre).max(axis=1))  # rounding
    lo = np.minimum(centre, end) - reach[:, None]
    hi = np.maximum(centre, end) + reach[:, None]
    return lo, hi


def shape_reaches(rows: np.ndarray, voxel_size: float, klo: np.ndarray, khi: np.ndarray) -> np.ndarray:
    """Whether boxes [klo, khi] can hold a point where edits `rows` change the density, beyond what
    their boxes say (broadcasting: rows [..., columns], boxes [..., 3]): the box's distance to the
    shape's core (the centre, or a capsule's segment), less the shape's reach, must fall short of the
    fade's end. This leaves out the corners of a sphere's box, half its volume; it errs towards meeting."""
    centre, end = rows[..., 2:5], rows[..., 5:8]
    gap = np.maximum(np.maximum(np.minimum(centre, end) - khi, klo - np.maximum(centre, end)), 0.0)
    reach = shape_reach(rows) + fades(rows, voxel_size)[1]
    margin = 1e-3 * voxel_size + 1e-6 * (1.0 + np.abs(centre).max(axis=-1))  # float32 rounding in the shaders
    return np.sqrt((gap * gap).sum(axis=-1)) < reach + margin


def _meets(rows: np.ndarray, voxel_size: float, klo: np.ndarray, khi: np.ndarray,
           lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """bool [m, n]: whether each of m sample boxes meets each of n edits' boxes and shapes."""
    a, b = klo[:, None, :], khi[:, None, :]
    meets = ((a <= hi[None]) & (b >= lo[None])).all(axis=2)
    return meets & shape_reaches(rows[None], voxel_size, a, b)


def touching(keys: Sequence[ChunkKey], edits: Edits, voxel_size: float,
             rows: np.ndarray | None = None) -> list[np.ndarray]:
    """Per key, the indices (ascending: the order they apply in) of the edits that can change the
    density somewhere in the chunk's sample box (see _meets). rows: only these edit indices."""
    keys = list(keys)
    if not keys or not len(edits):
        return [np.zeros(0, dtype=np.int64) for _ in keys]
    lo, hi = edits.bounds_for(voxel_size)
    index = np.arange(len(edits)) if rows is None else np.asarray(rows, dtype=np.int64)
    lo, hi, picked = lo[index], hi[index], edits.array[index]
    klo, khi = chunk_boxes(keys, voxel_size)
    out = []
    for start in range(0, len(keys), 256):  # bounded memory: 256 chunks x n edits at a time
        meets = _meets(picked, voxel_size, klo[start:start + 256], khi[start:start + 256], lo, hi)
        out.extend(index[row] for row in meets)
    return out


def _shape_distances(rows: np.ndarray, points: np.ndarray) -> np.ndarray:
    """float64 [n, m]: each edit's shape distance at each point (planet space), as edits.glsl has it."""
    p = points[None, :, :] - rows[:, None, 2:5]
    radius = rows[:, COLUMN["radius"], None]
    sphere = np.linalg.norm(p, axis=2) - radius
    frames = local_frames(rows[:, 2:5])
    q = np.abs(np.einsum("nmk,nak->nma", p, frames)) - radius[..., None]
    box = np.linalg.norm(np.maximum(q, 0.0), axis=2) + np.minimum(q.max(axis=2), 0.0)
    e = rows[:, 5:8] - rows[:, 2:5]
    len2 = (e * e).sum(axis=1)
    t = np.clip(np.einsum("nmk,nk->nm", p, e) / np.where(len2 > 0, len2, 1.0)[:, None], 0.0, 1.0)
    capsule = np.linalg.norm(p - t[..., None] * e[:, None, :], axis=2) - radius
    shape = rows[:, COLUMN["shape"], None]
    return np.where(shape == BOX, box, np.where(shape == CAPSULE, capsule, sphere))


def covered(keys: Sequence[ChunkKey], edits: Edits, voxel_size: float,
            touched: list[np.ndarray] | None = None) -> list[bool]:
    """Per key, whether the last edit reaching the chunk is a full-strength raise or dig whose shape
    holds every sample of the chunk: then each sample is solid (a raise) or empty (a dig), whatever
    the terrain, and the chunk has no surface, so it needs no density pass at all. The shapes are
    convex, so a box whose corners are inside is inside; the margin covers float32 rounding."""
    keys = list(keys)
    if not len(edits) or not keys:
        return [False] * len(keys)
    touched = touching(keys, edits, voxel_size) if touched is None else touched
    rows = edits.array
    lo, hi = chunk_boxes(keys, voxel_size)
    out = []
    for i, t in enumerate(touched):
        if not len(t):
            out.append(False)
            continue
        row = rows[t[-1]]
        if row[COLUMN["op"]] == FLATTEN or row[COLUMN["strength"]] != 1.0:
            out.append(False)
            continue
        corners = np.array([[(lo, hi)[c >> a & 1][i][a] for a in range(3)] for c in range(8)])
        margin = 1e-3 * voxel_size + 1e-6 * float(np.abs(row[2:5]).max())
        rough = float(rough_amplitude(row)) * ROUGH_NOISE_REACH  # the noise can pull the surface in this far
        out.append(bool((_shape_distances(row[None], corners) + rough < -margin).all()))
    return out


def changed_edits(old: Edits, new: Edits) -> np.ndarray:
    """The rows of both lists past their common prefix: the only edits whose boxes can hold a sample
    where the two lists' densities differ (undo and clear drop a tail; a stamp adds one)."""
    a, b = old.array, new.array
    n = min(len(a), len(b))
    same = np.flatnonzero((a[:n] != b[:n]).any(axis=1))
    prefix = int(same[0]) if len(same) else n
    parts = [arr[prefix:] for arr in (a, b)]
    rows = np.concatenate(parts) if any(len(p) for p in parts) else np.zeros((0, len(EDIT_COLUMNS)))
    return rows


def stale_keys(keys: Iterable[ChunkKey], old: Edits, new: Edits, voxel_size: float) -> set[ChunkKey]:
    """The chunks among `keys` whose samples a change from `old` to `new` edits can reach."""
    rows = changed_edits(old, new)
    keys = list(keys)
    if not len(rows) or not keys:
        return set()
    lo, hi = edit_bounds(rows, voxel_size)
    klo, khi = chunk_boxes(keys, voxel_size)
    stale = set()
    for start in range(0, len(keys), 1024):
        meets = _meets(rows, voxel_size, klo[start:start + 1024], khi[start:start + 1024], lo, hi).any(axis=1)
        stale.update(k for k, m in zip(keys[start:start + 1024], meets) if m)
    return stale


def lattice_boxes(edits: Edits, voxel_size: float) -> tuple[np.ndarray, np.ndarray]:
    """The edits' boxes in level-0 lattice units, for the planner's additions outside the band."""
    lo, hi = edits.bounds_for(voxel_size)
    return lo / voxel_size, hi / voxel_size


def stroke_stamps(points: Sequence[Sequence[float]], spacing: float,
                  carried: float | None = None) -> tuple[list[tuple[float, float, float]], float]:
    """Stamp centres along a polyline, one every `spacing` units of length.

    A new stroke (carried None) stamps at its first point. To go on with a stroke, pass the last point
    of the previous call first and the `carried` it returned (the length walked since its last stamp),
    so a stroke fed point by point stamps exactly where one fed all at once does.
    """
    if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"Brush spacing must be > 0, got {spacing!r}")
    pts = [tuple(float(c) for c in p) for p in points]
    if any(len(p) != 3 or not all(map(math.isfinite, p)) for p in pts):
        raise ValueError("stroke points must be finite (x, y, z) positions")
    stamps: list[tuple[float, float, float]] = []
    if not pts:
        return stamps, 0.0 if carried is None else carried
    if carried is None:
        stamps.append(pts[0])
        carried = 0.0
    for a, b in zip(pts, pts[1:]):
        length = math.dist(a, b)
        if length == 0.0:
            continue
        walked = spacing - carried  # distance along this segment of the next stamp
        while walked <= length:
            t = walked / length
            stamps.append(tuple(a[i] + (b[i] - a[i]) * t for i in range(3)))
            walked += spacing
        carried = length - (walked - spacing)
    return stamps, carried


def edit_records(edits: Edits, voxel_size: float) -> dict[str, np.ndarray]:
    """The edits as both backends apply them: float32 values precomputed in float64 (frames, inverses),
    and each centre as an integer lattice anchor plus a float32 offset, so a sample's position relative
    to the centre is exact at any planet size (the lattice difference is an exact integer)."""
    rows = edits.array
    centre = rows[:, 2:5]
    anchor = np.round(centre / voxel_size).astype(np.int64)
    offset = centre - anchor * voxel_size
    radius, strength, blend = (rows[:, COLUMN[c]] for c in ("radius", "strength", "blend"))
    end = rows[:, 5:8] - centre
    len2 = (end * end).sum(axis=1)
    start, stop = fades(rows, voxel_size)
    lo, hi = edits.bounds_for(voxel_size)
    f32 = np.float32
    return {
        # The edit's box relative to the centre: a sample outside it is skipped before its shape is
        # computed (both backends test it alike, in float32).
        "box_lo": (lo - centre).astype(f32),
        "box_hi": (hi - centre).astype(f32),
        "op": rows[:, COLUMN["op"]].astype(np.int32),
        "shape": rows[:, COLUMN["shape"]].astype(np.int32),
        "anchor": anchor,
        "offset": offset.astype(f32),
        "end": end.astype(f32),
        "frame": local_frames(centre).astype(f32),
        "radius": radius.astype(f32),
        "strength": strength.astype(f32),
        "blend": blend.astype(f32),
        "inv_blend": np.where(blend > 0, 1.0 / np.where(blend > 0, blend, 1.0), 0.0).astype(f32),
        "inv_len2": np.where(len2 > 0, 1.0 / np.where(len2 > 0, len2, 1.0), 0.0).astype(f32),
        "fade_start": start.astype(f32),
        "fade_end": stop.astype(f32),
        "inv_fade": (1.0 / (stop - start)).astype(f32),
        # Roughness: the noise's amplitude, its cells' inverse size and a seed from the centre's bits.
        "rough_amplitude": rough_amplitude(rows).astype(f32),
        "rough_scale": (1.0 / (ROUGH_CELL * radius)).astype(f32),
        "rough_seed": _rough_seeds(centre),
    }


def _rough_seeds(centres: np.ndarray) -> np.ndarray:
    """uint32 per centre: its roughness noise's seed (two stamps at one spot are rough alike)."""
    return np.array([int.from_bytes(hashlib.blake2b(np.ascontiguousarray(c, np.float64).tobytes(),
                                                    digest_size=4).digest(), "little") for c in centres],
                    dtype=np.uint32).reshape(len(centres))
