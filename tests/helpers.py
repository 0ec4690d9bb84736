"""What the tests share: joining and measuring chunk meshes, small test planets, and the planet in a
Blender scene (made through the installed extension's operators, as an artist makes it)."""

from __future__ import annotations

import hashlib

import numpy as np
from voxel_planets.core.settings import NoiseSettings, PlanetSettings, TerrainLayers

# -- meshes and planets without Blender ---------------------------------------------------------

# The layers a default planet has on, off: the tests' small planets are plain fBm unless a test says so.
PLAIN_TERRAIN = dict(continents=False, ridges=False, erosion=False)
PLAIN_LAYERS = TerrainLayers(**PLAIN_TERRAIN)

# A small rough planet at a fine voxel: steep relief in every chunk, so meshes and seams get tested hard.
NOISY = PlanetSettings(layers=PLAIN_LAYERS, radius=300.0, voxel_size=4.0,
                       noise=NoiseSettings(seed=7, frequency=1 / 90, amplitude=40.0, octaves=5, min_height=0.2))
# The same with overhangs and tunnels: warp and caves on.
CAVES = PlanetSettings(radius=300.0, voxel_size=4.0,
                       noise=NoiseSettings(seed=3, frequency=1 / 70, amplitude=30.0, octaves=4, min_height=0.2),
                       layers=TerrainLayers(**PLAIN_TERRAIN, warp=True, warp_frequency=1 / 150, warp_amplitude=20.0,
                                            caves=True, cave_frequency=1 / 40, cave_depth_min=6.0))


def viewer_at(direction, altitude, planet):
    """A viewer `altitude` above the planet's radius, along `direction`."""
    d = np.asarray(direction, dtype=float)
    return tuple(d / np.linalg.norm(d) * (planet.radius + altitude))


def generate(gl, keys, planet, transitions=True):
    """A plan's meshes, in key order, with its transition masks (or none)."""
    from voxel_planets.lod import transition_masks

    keys = sorted(keys)
    masks = transition_masks(keys)
    return gl.generate(keys, planet, transitions=[masks[k] if transitions else 0 for k in keys])


def shared_vertex_spread(meshes) -> float:
    """Largest distance between copies of one vertex emitted by different chunks (planet units)."""
    from voxel_planets.bake.weld import edge_keys

    keys = edge_keys(meshes)
    pos = np.concatenate([m.planet_positions() for m in meshes])
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return float(np.abs(pos - pos[first][inverse.ravel()]).max())


def join(meshes):
    """One mesh from many chunks, merging vertices whose planet-space positions are equal."""
    positions, normals, triangles, base = [], [], [], 0
    for m in meshes:
        positions.append(m.planet_positions())
        normals.append(m.normals)
        triangles.append(m.triangles.astype(np.int64) + base)
        base += m.vertex_count
    p = np.concatenate(positions)
    unique, inverse = np.unique(np.round(p, 6), axis=0, return_inverse=True)
    return unique, np.concatenate(normals), inverse.ravel()[np.concatenate(triangles)], p


def topology(vertices, triangles):
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return {
        "euler": len(vertices) - len(unique) + len(triangles),
        "boundary_edges": int((counts == 1).sum()),
        "nonmanifold_edges": int((counts > 2).sum()),
    }


def min_angles(vertices, triangles) -> np.ndarray:
    """Each triangle's smallest interior angle, in degrees (0 for a degenerate one)."""
    p = np.asarray(vertices, dtype=np.float64)
    a, b, c = (p[triangles[:, i]] for i in range(3))

    def angle(u, v):
        lengths = np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)
        cos = np.einsum("ij,ij->i", u, v) / np.where(lengths > 0, lengths, 1.0)
        return np.where(lengths > 0, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))), 0.0)

    return np.minimum(np.minimum(angle(b - a, c - a), angle(a - b, c - b)), angle(a - c, b - c))


def area_volume(vertices, triangles):
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return area, volume


def digest(meshes) -> str:
    h = hashlib.sha256()
    for m in meshes:
        h.update(repr(tuple(m.key)).encode())
        for arr in (m.positions, m.normals, m.triangles):
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def chunk_boxes(planet, level=0):
    """(x, y, z, nearest, farthest distance of the chunk's box from the centre) for every chunk of a
    level in the planet's bounding cube."""
    size = planet.voxel_size * (16 << level)
    n = int(np.ceil(planet.outer_radius / size)) + 1
    for x in range(-n, n):
        for y in range(-n, n):
            for z in range(-n, n):
                lo = np.array([x, y, z]) * size
                near = np.linalg.norm(np.clip(0, lo, lo + size))
                far = np.linalg.norm(np.maximum(np.abs(lo), np.abs(lo + size)))
                yield x, y, z, near, far


def nonmanifold_vertices(triangles) -> int:
    """Vertices whose surrounding triangles do not form one closed fan (two sheets touching at a point).

    Assumes every edge has exactly two triangles (check topology() first)."""
    t = np.asarray(triangles, dtype=np.int64)
    nxt = np.concatenate([t[:, [1, 2]], t[:, [2, 0]], t[:, [0, 1]]], axis=0)
    centre = np.concatenate([t[:, 0], t[:, 1], t[:, 2]])
    order = np.argsort(centre, kind="stable")
    centre, link = centre[order], nxt[order]
    bounds = np.flatnonzero(np.diff(centre)) + 1
    bad = 0
    for block in np.split(np.arange(len(centre)), bounds):
        following = dict(zip(link[block, 0].tolist(), link[block, 1].tolist()))
        if len(following) != len(block):
            bad += 1
            continue
        start = next(iter(following))
        v, steps = following[start], 1
        while v != start and steps <= len(block):
            v, steps = following[v], steps + 1
        bad += steps != len(block)
    return bad


def assert_closed_plan(meshes, planet) -> None:
    """A plan's chunk meshes weld into one closed, consistently wound 2-manifold, every copy of a
    shared vertex where the others are."""
    from voxel_planets.bake import weld_chunks

    welded = weld_chunks(meshes)
    topo = topology(welded.positions, welded.triangles)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
    assert nonmanifold_vertices(welded.triangles) == 0
    # Chunks meet on shared positions: every copy of a vertex lies where the others do.
    assert shared_vertex_spread(meshes) < 1e-6 * planet.radius
    # Consistently wound: each directed edge once, its reverse once.
    t = welded.triangles
    directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed)


def surface_keys(planet, level=0, limit=None):
    """Chunks of one level whose box meets the surface band (cheap stand-in for a LOD plan)."""
    keys = [(level, x, y, z) for x, y, z, near, far in chunk_boxes(planet, level)
            if near <= planet.outer_radius and far >= planet.inner_radius]
    return keys[:limit] if limit else keys


def tall_planet(settings=None, voxel_size: float = 8.0):
    """A 300-unit planet under 600 units of smooth fBm: every level of a small plan has surface.
    settings: the core.settings module to build it from (the installed extension's, for its code)."""
    if settings is None:
        from voxel_planets.core import settings
    return settings.PlanetSettings(layers=settings.TerrainLayers(**PLAIN_TERRAIN), radius=300.0, voxel_size=voxel_size,
                                   noise=settings.NoiseSettings(frequency=1 / 2000, amplitude=600.0, min_height=0.0))


# -- the installed extension in Blender -------------------------------------------------------------
def ext(installed, name):
    """A module of the installed extension (imported if nothing imported it yet)."""
    import importlib

    return importlib.import_module(f"{installed.__name__}.{name}")


def make_planet(bpy, location=(0, 0, 0), **settings):
    # The tests that render light their own scenes (test_planet_look): no sun of the add's own.
    bpy.ops.planet.add(radius=settings.pop("radius", 300.0), generate=False, add_sun=False, space_world=False)
    obj = bpy.context.active_object
    obj.location = location
    props = obj.planet
    defaults = dict(voxel_size=8.0, amplitude=40.0, frequency=1 / 120, octaves=4, rings=2, min_height=0.2,
                    atmosphere=False, clouds=False, **PLAIN_TERRAIN)  # geometry tests: the bare ground
    for name, value in {**defaults, **settings}.items():
        setattr(props, name, value)
    return obj


def make_camera(bpy, location):
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    cam.location = location
    bpy.context.view_layer.update()
    return cam


def chunk_objects(bpy, obj):
    return [o for o in bpy.data.objects if o.get("voxel_planet_uid") == obj.planet.uid]


def mesh_digest(objects) -> str:
    h = hashlib.sha256()
    for o in sorted(objects, key=lambda o: o.name):
        me = o.data
        co = np.zeros(len(me.vertices) * 3, np.float32)
        me.vertices.foreach_get("co", co)
        tri = np.zeros(len(me.loops), np.int32)
        me.loops.foreach_get("vertex_index", tri)
        h.update(o.name.encode() + co.tobytes() + tri.tobytes() + np.array(o.location, np.float64).tobytes())
    return h.hexdigest()


def orphan_meshes(bpy):
    return [m for m in bpy.data.meshes if m.users == 0]


class Recorder:
    """A stand-in for bpy's UILayout that checks every property and operator a panel names."""

    def __init__(self, bpy):
        self.bpy, self.calls = bpy, []

    def _sub(self, *args, **kwargs):
        return self

    row = column = box = split = _sub

    def progress(self, **kwargs):
        self.calls.append(("progress", kwargs.get("text", "")))

    def prop(self, data, name, **kwargs):
        assert name in data.bl_rna.properties, f"{type(data).__name__} has no property {name}"
        self.calls.append(("prop", name))

    def operator(self, idname, **kwargs):
        category, name = idname.split(".")
        assert getattr(getattr(self.bpy.ops, category), name).get_rna_type(), idname
        self.calls.append(("operator", idname))
        return type("Props", (), {})()

    def menu(self, idname, **kwargs):
        assert hasattr(self.bpy.types, idname), idname
        self.calls.append(("menu", idname))

    def label(self, **kwargs):
        self.calls.append(("label", kwargs.get("text", "")))

    def template_color_ramp(self, data, name, **kwargs):
        assert name in data.bl_rna.properties
        self.calls.append(("ramp", name))
