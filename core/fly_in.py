"""A camera's fall from orbit to the ground, as numbers: where the ground is along a ray from the
planet's centre (from the chunk meshes the generator makes there), and the camera's place and view for
each frame, its height falling geometrically so that each frame covers the same share of the height
left: slow near the ground, fast in orbit, as the eye judges speed. Planet space, float64, no bpy."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .chunks import CHUNK_CELLS, ChunkKey

GROUND_SEARCH_STEP = 0.5  # chunks between the points whose chunks are searched for the ground


def column_keys(up: np.ndarray, inner_radius: float, outer_radius: float, voxel_size: float) -> list[ChunkKey]:
    """The level-0 chunks a ray from the centre along `up` (a unit vector) crosses between the two
    radii: where the ground under a point of the surface band is."""
    edge = CHUNK_CELLS * voxel_size
    steps = max(2, int(np.ceil((outer_radius - inner_radius) / (GROUND_SEARCH_STEP * edge))) + 1)
    points = np.outer(np.linspace(inner_radius, outer_radius, steps), up)
    # The chunks either side of a border the ray runs along are searched too: a hit there counts.
    cells = np.unique(np.floor(np.concatenate([points, points + 1e-6 * edge, points - 1e-6 * edge]) / edge)
                      .astype(np.int64), axis=0)
    return sorted((0, int(x), int(y), int(z)) for x, y, z in cells)


def highest_hit(up: np.ndarray, positions: np.ndarray, triangles: np.ndarray) -> float | None:
    """The largest distance from the centre at which the ray from the centre along `up` meets one of
    the triangles (positions planet space, float64 (V, 3); triangles (T, 3)): the ground an eye above
    it sees (an overhang's top, not the cave below). None where the ray meets none."""
    if not len(triangles):
        return None
    a, b, c = (positions[triangles[:, i]] for i in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(up, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = -a  # the ray starts at the centre (the origin of planet space)
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ up) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    hit = ok & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t > 0.0)
    return float(t[hit].max()) if hit.any() else None


def fly_in_path(up: Sequence[float], ground_radius: float, start_altitude: float, end_height: float,
                end_pitch: float, frames: int,
                ahead: Sequence[float] | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """(location, forward unit vector) per frame, planet space: straight down over the point `up` (a
    direction from the centre) from `start_altitude` above the ground to `end_height` above it, the
    height falling geometrically; the view turns from the planet's centre (straight down) to `end_pitch`
    radians above the horizontal (negative: below it) facing `ahead` (any direction; its part across
    `up`), as the height falls, so the horizon comes into view as the ground comes near."""
    up = np.asarray(up, np.float64)
    up = up / np.linalg.norm(up)
    if start_altitude <= end_height or end_height <= 0.0:
        raise ValueError("the start altitude must be above the end height, and the end height above 0")
    if frames < 2:
        raise ValueError("a fly-in needs at least two frames")
    ahead = np.asarray(ahead if ahead is not None else (0.0, 0.0, 1.0), np.float64)
    ahead = ahead - up * (ahead @ up)
    if np.linalg.norm(ahead) < 1e-9:  # `ahead` along `up`: any direction across it
        ahead = np.cross(up, (1.0, 0.0, 0.0) if abs(up[0]) < 0.9 else (0.0, 1.0, 0.0))
    ahead /= np.linalg.norm(ahead)
    share = np.linspace(0.0, 1.0, frames)
    heights = start_altitude * (end_height / start_altitude) ** share
    turn = share * share * (3.0 - 2.0 * share)  # smoothstep: no jolt at either end
    pitch = -0.5 * np.pi + (end_pitch + 0.5 * np.pi) * turn
    out = []
    for height, angle in zip(heights, pitch):
        forward = np.cos(angle) * ahead + np.sin(angle) * up
        out.append((up * (ground_radius + height), forward / np.linalg.norm(forward)))
    return out
