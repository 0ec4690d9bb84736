"""Transvoxel transition cells in numpy, step for step what transition_count.comp, transition_emit.comp and
emit_vertices.comp do (the shared functions are in transitions.glsl).

Topology and geometry are kept apart so the surface is closed whatever the geometry does:
  * topology: on a face that meets a coarser chunk, one transition cell per coarse face square joins the
    fine crossings on the face (the regular cells' vertices) to the coarse crossings on it (exactly the
    coarse neighbour's vertices: same samples, same interpolation); see transvoxel_tables.py;
  * geometry: the regular vertices within one cell of that face move inward by up to TRANSITION_WIDTH,
    projected onto their tangent plane (Lengyel's secondary positions, thesis ch. 4), so the
    transition cells get room of their own and do not overlap the regular ones. A vertex on another face
    of the chunk stays on that face. Across a face to a sibling (same parent) the neighbour has the same
    transition faces, so both move a shared vertex alike; across a face to another parent's chunk, which
    may not move it, the shift fades out over the last cell instead.

Output order: coarse vertices by slot (axis, then coarse sample z, y, x), transition triangles by face
(bit order of the mask), then cell (u fastest), then table order; the GPU writes the same order.
"""

from __future__ import annotations

import numpy as np

from ..core.chunks import (
    AGREE_EDGE_SHIFT,
    AGREE_FACE_SHIFT,
    FACES,
    TRANSITION_FACE_BITS,
    ChunkKey,
    agree_edge_bit,
    face_axes,
    face_bit,
)
from . import transvoxel_tables as tv
from .edge_clamp import edge_clamp  # the same clamp as the regular vertices
from .layout import CELLS, SAMPLES

TRANSITION_WIDTH = np.float32(0.5)  # of a fine cell: the slab the transition cells get (a fraction, per Lengyel)
COARSE = CELLS // 2 + 1  # 9 coarse samples per chunk edge
COARSE_SLOTS = 3 * COARSE**3


def flips_winding(axis: int, side: int) -> bool:
    """Whether the cell frame (u, v, inward normal) is left-handed in chunk space."""
    odd = axis == 1  # (u, v, axis) is (1, 2, 0), (0, 2, 1) or (0, 1, 2)
    return odd != (side == 1)


def sibling_faces(key: ChunkKey) -> int:
    """Faces of the chunk that face a sibling (same parent): the neighbour there has the same transition
    faces wherever it touches this chunk, so shared vertices move the same way in both."""
    faces = 0
    for a, coord in enumerate(key[1:]):
        faces |= face_bit(a, 0 if coord & 1 else 1)
    return faces


def agreement(mask: int, siblings: int, well_shaped: bool) -> tuple[int, int]:
    """(faces, edges) of the chunk across which shared vertices may move: the plan's agreement bits
    (lod/transitions.py) for well-shaped triangles, else the sibling faces and the edges between two."""
    if well_shaped:
        return (mask >> AGREE_FACE_SHIFT) & TRANSITION_FACE_BITS, mask >> AGREE_EDGE_SHIFT
    edges = 0
    for e in range(3):
        u, v = face_axes(e)
        for su in (0, 1):
            for sv in (0, 1):
                if siblings & face_bit(u, su) and siblings & face_bit(v, sv):
                    edges |= agree_edge_bit(e, su, sv)
    return siblings, edges >> AGREE_EDGE_SHIFT


def _edge_index(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The agreement-bit index (edge_bit order) of the chunk edge where faces `first` and `second`
    (2 * axis + side, on different axes, first's axis the lower) meet."""
    return 4 * (3 - first // 2 - second // 2) + first % 2 + 2 * (second % 2)


def secondary_positions(p: np.ndarray, normals: np.ndarray, transitions: int, siblings: int,
                        well_shaped: bool = True) -> np.ndarray:
    """Regular vertex positions (cell units, float32) moved out of the transition cells' way.

    A vertex on one or two faces that meet no coarser chunk is shared with the chunks beyond them: it
    moves only where their agreement bits allow, and the fade towards the other faces (over the last
    cell) is decided from what those chunks know alike, so every copy moves the same way.

    Lengyel projects the move onto the vertex's tangent plane, which also slides the vertex sideways,
    along the face; where neighbouring normals differ (caves), two vertices can slide together into a
    sliver. For well-shaped triangles the vertex keeps only the projected move along the transition
    faces' axes: as far in as Lengyel's, and off its tangent plane by at most 0.385 of the move (0.19
    of a cell beside one face)."""
    p = p.astype(np.float32)
    agree_faces, agree_edges = agreement(transitions, siblings, well_shaped)
    delta = np.zeros_like(p)
    free_axes = np.ones_like(p)
    depths, on_faces = {}, np.zeros(len(p), dtype=np.int64)  # the plain faces each vertex lies on
    for a, side in FACES:
        depth = p[:, a] if side == 0 else np.float32(CELLS) - p[:, a]  # cells from this face
        if transitions & face_bit(a, side):
            near = depth < 1
            sign = np.float32(1 if side == 0 else -1)
            delta[near, a] += sign * (np.float32(1) - depth[near]) * TRANSITION_WIDTH
            continue
        on = depth == 0
        free_axes[on, a] = 0  # on this face: stay on it
        on_faces |= on.astype(np.int64) << (2 * a + side)
        depths[(a, side)] = depth
    count = np.zeros(len(p), dtype=np.int64)
    for f in range(6):
        count += (on_faces >> f) & 1
    lowest = np.zeros(len(p), dtype=np.int64)
    for f in range(5, -1, -1):
        lowest = np.where((on_faces >> f) & 1 != 0, f, lowest)
    highest = np.zeros(len(p), dtype=np.int64)
    for f in range(6):
        highest = np.where((on_faces >> f) & 1 != 0, f, highest)
    # On the faces themselves: the neighbour across (one face) or the chunks around the edge (two).
    fade = np.ones(len(p), dtype=np.float32)
    on_one = (agree_faces >> lowest) & 1 != 0
    on_two = (agree_edges >> _edge_index(lowest, highest)) & 1 != 0
    fade[((count == 1) & ~on_one) | ((count == 2) & ~on_two)] = 0
    # Towards a face it is not on, a vertex fades out unless the chunk beyond moves it alike: a
    # sibling; for a vertex of this chunk alone, an agreeing neighbour; for one on a face, the chunks
    # around the edge between the two faces.
    for (a, side), depth in depths.items():
        f = 2 * a + side
        free = np.full(len(p), bool(siblings & face_bit(a, side)))
        free |= (count == 0) & bool(agree_faces & (1 << f))
        if (count == 1).any():
            other = lowest // 2 != a
            edge = _edge_index(np.minimum(lowest, f), np.maximum(lowest, f))
            free |= (count == 1) & other & ((agree_edges >> np.where(other, edge, 0)) & 1 != 0)
        fade = np.where(free | (depth == 0), fade, np.minimum(fade, depth))
    delta *= fade[:, None]
    along = np.sum(delta * normals, axis=-1, dtype=np.float32)
    shift = delta - normals * along[:, None]  # Lengyel: onto the tangent plane, (I - n n^T) delta
    if well_shaped:  # straight in from the faces: a sideways slide can bring two vertices together
        shift = np.where(delta != 0, shift, np.float32(0))
    moved = np.clip(p + shift * free_axes, np.float32(0), np.float32(CELLS))
    return np.where((fade > 0)[:, None], moved, p).astype(np.float32)


def coarse_slot(start: np.ndarray, axis: np.ndarray) -> np.ndarray:
    s = start // 2
    return ((axis * COARSE + s[..., 2]) * COARSE + s[..., 1]) * COARSE + s[..., 0]


def _face_points(a: int, side: int, uu: np.ndarray, vv: np.ndarray) -> np.ndarray:
    """3D sample coordinates (x, y, z) of face points (uu, vv) on face (a, side)."""
    u_ax, v_ax = face_axes(a)
    pts = np.zeros(uu.shape + (3,), dtype=np.int64)
    pts[..., a] = side * CELLS
    pts[..., u_ax] = uu
    pts[..., v_ax] = vv
    return pts


def _coarse_edges(d: np.ndarray, transitions: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(slots, starts, axes) of the crossed coarse edges on transition faces, by slot."""
    starts, axes = [], []
    even = np.arange(0, SAMPLES, 2)
    for a, side in FACES:
        if not transitions & face_bit(a, side):
            continue
        u_ax, v_ax = face_axes(a)
        for along, e in ((0, u_ax), (1, v_ax)):
            lo = even[:-1]
            uu, vv = np.meshgrid(lo, even, indexing="xy") if along == 0 else np.meshgrid(even, lo, indexing="xy")
            pts = _face_points(a, side, uu.ravel(), vv.ravel())
            starts.append(pts)
            axes.append(np.full(len(pts), e, dtype=np.int64))
    start = np.concatenate(starts)
    axis = np.concatenate(axes)
    end = start + 2 * np.eye(3, dtype=np.int64)[axis]
    crossed = (d[start[:, 2], start[:, 1], start[:, 0]] < 0) != (d[end[:, 2], end[:, 1], end[:, 0]] < 0)
    start, axis = start[crossed], axis[crossed]
    slots, first = np.unique(coarse_slot(start, axis), return_index=True)
    return slots, start[first], axis[first]


def transition_mesh(d: np.ndarray, grad: np.ndarray, vertex_of_edge: np.ndarray, regular_vertices: int,
                    transitions: int, well_shaped: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(coarse vertex positions in cell units, their normals, transition triangles) for one chunk.

    d: the chunk's 17**3 surface samples [z, y, x]; grad: their central-difference gradients;
    vertex_of_edge: regular vertex index per (sample, axis), as in reference_mc.py.
    """

    t_min, t_max = edge_clamp(well_shaped)

    slots, start, axis = _coarse_edges(d, transitions)
    end = start + 2 * np.eye(3, dtype=np.int64)[axis]
    d0 = d[start[:, 2], start[:, 1], start[:, 0]]
    d1 = d[end[:, 2], end[:, 1], end[:, 0]]
    t = np.clip(d0 / (d0 - d1), t_min, t_max)
    pos = start.astype(np.float32)
    rows = np.arange(len(axis))
    pos[rows, axis] = pos[rows, axis] + np.float32(2) * t
    g0 = grad[start[:, 2], start[:, 1], start[:, 0]]
    g1 = grad[end[:, 2], end[:, 1], end[:, 0]]
    g = g0 + t[:, None] * (g1 - g0)
    nrm = g / np.sqrt(np.sum(g * g, axis=-1, keepdims=True))

    cells = np.arange(CELLS // 2)
    cu, cv = (c.ravel() for c in np.meshgrid(cells, cells, indexing="xy"))  # u fastest
    triangles = []
    for a, side in FACES:
        if not transitions & face_bit(a, side):
            continue
        u_ax, v_ax = face_axes(a)
        case = np.zeros(len(cu), dtype=np.int64)
        for bit, (i, j) in enumerate(tv.FINE):
            pts = _face_points(a, side, 2 * cu + i, 2 * cv + j)
            case |= (d[pts[:, 2], pts[:, 1], pts[:, 0]] < 0).astype(np.int64) << bit
        edges = tv.TRANSITION_TABLE[case]  # (64, 36), -1 padded
        valid = edges >= 0
        e = np.where(valid, edges, 0)
        su = 2 * cu[:, None] + tv.TEDGE_START[e, 0]
        sv = 2 * cv[:, None] + tv.TEDGE_START[e, 1]
        s3 = _face_points(a, side, su, sv)
        ax3 = np.where(tv.TEDGE_AXIS[e] == 0, u_ax, v_ax)
        fine = vertex_of_edge[((s3[..., 2] * SAMPLES + s3[..., 1]) * SAMPLES + s3[..., 0]) * 3 + ax3]
        coarse = regular_vertices + np.searchsorted(slots, coarse_slot(s3, ax3))
        index = np.where(tv.TEDGE_LENGTH[e] == 1, fine, coarse)[valid].reshape(-1, 3)
        if flips_winding(a, side):
            index = index[:, [0, 2, 1]]
        triangles.append(index)
    tri = np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)
    return pos, nrm.astype(np.float32), tri.astype(np.uint32)
