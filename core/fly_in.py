"""A camera's fall from orbit to the ground, as numbers: where the ground is along a ray from the
planet's centre (from the chunk meshes the generator makes there), and the camera's place and view for
each frame, its height falling geometrically so that each frame covers the same share of the height
left: slow near the ground, fast in orbit, as the eye judges speed. Planet space, float64, no bpy."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .chunks import CHUNK_CELLS, ChunkKey

GROUND_SEARCH_STEP = 0.5  # chunks between the points whose chunks are searched for the ground
# The relief scan: headings around the end point, and the distances (a geometric series, from this
# share of the eye's horizon out to this many horizons) at which the ground's height is looked up.
RELIEF_HEADINGS = 16
RELIEF_DISTANCES = 14
RELIEF_NEAREST, RELIEF_FARTHEST = 0.5, 30.0
RELIEF_MAX_ARC = 0.25 * np.pi  # on a small planet, the scan stops an eighth of the way round


def column_keys(up: np.ndarray, inner_radius: float, outer_radius: float, voxel_size: float,
                level: int = 0) -> list[ChunkKey]:
    """The chunks of `level` a ray from the centre along `up` (a unit vector) crosses between the two
    radii: where the ground under a point of the surface band is."""
    edge = (CHUNK_CELLS << level) * voxel_size
    steps = max(2, int(np.ceil((outer_radius - inner_radius) / (GROUND_SEARCH_STEP * edge))) + 1)
    points = np.outer(np.linspace(inner_radius, outer_radius, steps), up)
    # The chunks either side of a border the ray runs along are searched too: a hit there counts.
    cells = np.unique(np.floor(np.concatenate([points, points + 1e-6 * edge, points - 1e-6 * edge]) / edge)
                      .astype(np.int64), axis=0)
    return sorted((level, int(x), int(y), int(z)) for x, y, z in cells)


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


def horizon_distance(radius: float, height: float) -> float:
    """How far an eye `height` above a smooth sphere of `radius` sees: its horizon, along the ground."""
    return radius * float(np.arccos(radius / (radius + height)))


def relief_points(up: Sequence[float], radius: float, eye_height: float) -> tuple[np.ndarray, np.ndarray]:
    """(headings (H, 3), directions from the centre (H, D, 3)): unit vectors across `up`, and the points
    of the ground at the scan's distances along each (great circles from `up`), for relief_heading."""
    up = np.asarray(up, np.float64) / np.linalg.norm(up)
    across = np.cross(up, (1.0, 0.0, 0.0) if abs(up[0]) < 0.9 else (0.0, 1.0, 0.0))
    across /= np.linalg.norm(across)
    other = np.cross(up, across)
    angles = np.arange(RELIEF_HEADINGS) * (2.0 * np.pi / RELIEF_HEADINGS)
    headings = np.outer(np.cos(angles), across) + np.outer(np.sin(angles), other)
    horizon = horizon_distance(radius, eye_height)
    arcs = np.minimum(horizon * np.geomspace(RELIEF_NEAREST, RELIEF_FARTHEST, RELIEF_DISTANCES) / radius,
                      RELIEF_MAX_ARC)
    directions = (np.cos(arcs)[None, :, None] * up + np.sin(arcs)[None, :, None] * headings[:, None, :])
    return headings, directions


def relief_view(up: Sequence[float], directions: np.ndarray, ground: np.ndarray,
                eye_radius: float) -> tuple[int, float, float]:
    """(heading, distance, angle): the heading (index into relief_points' headings) in which the
    farthest ground rises into the eye's view, how far that ground is and the highest elevation angle
    (radians) of the ground that way. ground: (H, D) distances from the centre of the ground at `directions`, nan where
    unknown; the eye stands `eye_radius` from the centre along `up`. A point shows where its elevation
    angle from the eye is above every nearer point's and above the eye's horizon (the sea-level sphere
    through the lowest ground found). The farthest point shown wins, then the highest angle."""
    up = np.asarray(up, np.float64) / np.linalg.norm(up)
    eye = up * eye_radius
    lowest = float(np.nanmin(ground)) if np.isfinite(ground).any() else eye_radius
    horizon_angle = -float(np.arccos(min(1.0, lowest / eye_radius)))
    best, best_score = 0, (-1.0, -np.inf)
    for h in range(ground.shape[0]):
        seen_above, farthest, top = horizon_angle, -1.0, -np.inf
        for d in range(ground.shape[1]):
            if not np.isfinite(ground[h, d]):
                continue
            to_point = directions[h, d] * ground[h, d] - eye
            distance = float(np.linalg.norm(to_point))
            angle = float(np.arcsin(np.clip(to_point @ up / distance, -1.0, 1.0)))
            if angle > seen_above:
                seen_above, farthest = angle, distance
            top = max(top, angle)
        if (farthest, top) > best_score:
            best, best_score = h, (farthest, top)
    return best, best_score[0], best_score[1]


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
