"""The per-vertex height the material reads (snow line, shore, biomes) is the terrain's, not the
straight cell edge's: a coarse chunk and a fine one give the same ground the same height."""

import numpy as np


def _sphere_edge_vertices(radius: float, cell: float, count: int, seed: int = 1) -> np.ndarray:
    """Where marching cubes puts vertices on a sphere's grid edges of `cell` (linear in the distance)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        axis = int(np.argmax(np.abs(d)))  # an edge along the axis the surface crosses most steeply
        p = np.rint(d * radius / cell) * cell
        p[axis] = np.floor(d[axis] * radius / cell) * cell
        a, b = p.copy(), p.copy()
        b[axis] += cell
        ra, rb = np.linalg.norm(a) - radius, np.linalg.norm(b) - radius
        if ra * rb >= 0.0:
            continue
        t = ra / (ra - rb)
        out.append(a + t * (b - a))
    return np.array(out)


def test_coarse_chunks_give_the_sphere_its_own_height():
    from voxel_planets.core.attributes import surface_height_slope
    from voxel_planets.core.settings import PlanetSettings

    planet = PlanetSettings(radius=200000.0, voxel_size=1.0)
    top = planet.noise.elevation_bound
    for level in (6, 10, 14):
        cell = 2.0**level
        p = _sphere_edge_vertices(planet.radius, cell, 400)
        normals = p / np.linalg.norm(p, axis=1, keepdims=True)
        plain, _ = surface_height_slope(p, normals, planet)
        edge, _ = surface_height_slope(p, normals, planet, np.full(len(p), cell))
        assert np.abs(edge).max() * top < 1e-6 * planet.radius  # on the sphere, at every level
        if level == 14:  # 16 km cells: the straight edges cut tens of metres inside
            assert plain.min() * top < -50.0
    off_grid = np.array([[planet.radius * 0.6 + 0.3, planet.radius * 0.8 + 0.4, 0.25]])
    same, _ = surface_height_slope(off_grid, off_grid, planet, np.array([4.0]))
    plain, _ = surface_height_slope(off_grid, off_grid, planet)
    assert same[0] == plain[0]  # a vertex off the grid (a transition cell's) keeps its own distance
