"""Render detail lands where the planet is: with *Render Voxel Size* and *Render Rings* set, every
path that builds at render detail (frame changes in background mode, F12 renders, the three sources of
*Convert to Mesh*) puts its geometry in the planet's surface band in world space, also for a planet
Empty that is moved, rotated and scaled, a render covers what the viewport-detail render covers, and
the viewport's chunks come back afterwards exactly as they were."""

import numpy as np
import pytest
from helpers import chunk_objects, mesh_digest
from test_first_hour import render_coverage, small_planet

VIEWPORT_VOXEL = 8.0
VIEWPORT_RINGS = 2
CAMERA_OFFSET = (0.0, -420.0, 120.0)  # in the planet's space: 150 m above the ground, seeing it whole


def object_level(o) -> int:
    """The LOD level of a region object ("L<level>_x_y_z") or a per-level bake ("... L<level>")."""
    label = o.get("voxel_planet_region") or o.name.rsplit(" ", 1)[-1]
    assert label.startswith("L"), o.name
    return int(label[1:].split("_")[0])


def band_excess(obj, objects, planet) -> tuple[float, int]:
    """(how far the farthest vertex lies outside the planet's surface band, in cells of its own
    object's level; the vertices checked), measured from the Empty in world space. A marching-cubes
    vertex lies on a lattice edge next to the surface, so anything within the band's radii widened
    by one cell is in place."""
    scale = obj.matrix_world.to_scale()
    assert max(scale) == pytest.approx(min(scale))  # the tests scale uniformly
    centre = np.array(obj.matrix_world.translation)
    worst, count = 0.0, 0
    for o in objects:
        if o.type != "MESH" or not len(o.data.vertices):
            continue
        co = np.zeros(len(o.data.vertices) * 3, np.float32)
        o.data.vertices.foreach_get("co", co)
        m = np.array(o.matrix_world, dtype=np.float64)
        world = co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]
        radii = np.linalg.norm(world - centre, axis=1) / scale[0]
        cell = planet.voxel_size * 2 ** object_level(o)
        outside = np.maximum(planet.inner_radius - radii, radii - planet.outer_radius).max()
        worst = max(worst, outside / cell)
        count += len(radii)
    return worst, count


def assert_in_band(obj, objects, planet) -> None:
    excess, count = band_excess(obj, objects, planet)
    assert count, "nothing was built"
    assert excess <= 1.0, f"vertices lie {excess:.1f} cells outside the surface band"


def place(bpy, obj, camera, transformed: bool) -> None:
    from mathutils import Matrix, Vector

    if transformed:
        obj.location = (150.0, -80.0, 40.0)
        obj.rotation_euler = (0.4, -0.3, 0.9)
        obj.scale = (1.5, 1.5, 1.5)
    bpy.context.view_layer.update()
    centre = obj.matrix_world.translation
    eye = obj.matrix_world @ Vector(CAMERA_OFFSET)
    camera.matrix_world = Matrix.LocRotScale(eye, (centre - eye).to_track_quat("-Z", "Y"), None)
    camera.data.clip_start, camera.data.clip_end = 1.0, 5000.0
    bpy.context.view_layer.update()


@pytest.mark.render
@pytest.mark.parametrize(("render_voxel", "render_rings", "transformed"), [
    (VIEWPORT_VOXEL / 4, VIEWPORT_RINGS + 1, True),
    (VIEWPORT_VOXEL / 2, VIEWPORT_RINGS - 1, False),
    (VIEWPORT_VOXEL, VIEWPORT_RINGS + 1, False),
    (VIEWPORT_VOXEL * 2, VIEWPORT_RINGS - 1, True),
])
def test_render_detail_lands_on_the_planet(factory_scene, installed, bpy_session, tmp_path,
                                           render_voxel, render_rings, transformed):
    bpy = bpy_session
    scene = factory_scene
    obj = small_planet(bpy, voxel_size=VIEWPORT_VOXEL, rings=VIEWPORT_RINGS)
    place(bpy, obj, scene.camera, transformed)
    bpy.ops.planet.refresh()
    viewport = mesh_digest(chunk_objects(bpy, obj))
    viewport_planet, _ = obj.planet.to_settings()
    assert_in_band(obj, chunk_objects(bpy, obj), viewport_planet)

    coverage_viewport_detail = render_coverage(bpy, scene, tmp_path)  # no render detail of its own yet
    obj.planet.render_voxel_size, obj.planet.render_rings = render_voxel, render_rings
    render_planet, render_lod = obj.planet.to_settings(render=True)
    assert (render_planet.voxel_size, render_lod.rings) == (render_voxel, render_rings)

    # A frame change in background mode builds at render detail, where the planet is.
    scene.frame_set(2)
    assert_in_band(obj, chunk_objects(bpy, obj), render_planet)
    # So does an F12 render, and it covers what the viewport-detail render covered.
    coverage = render_coverage(bpy, scene, tmp_path)
    assert_in_band(obj, chunk_objects(bpy, obj), render_planet)
    assert coverage > 0.05
    assert abs(coverage - coverage_viewport_detail) <= 0.02, (coverage, coverage_viewport_detail)

    # Back to the viewport: its chunks come back at viewport detail, exactly as before.
    scene.frame_set(1)
    bpy.ops.planet.refresh()
    assert mesh_digest(chunk_objects(bpy, obj)) == viewport


@pytest.mark.parametrize("source", ["SHOWN", "UNIFORM", "CAMERA_PATH"])
def test_conversions_at_render_detail_land_on_the_planet(factory_scene, installed, bpy_session, source):
    bpy = bpy_session
    scene = factory_scene
    obj = small_planet(bpy, voxel_size=VIEWPORT_VOXEL, rings=VIEWPORT_RINGS,
                       render_voxel_size=VIEWPORT_VOXEL / 2, render_rings=VIEWPORT_RINGS + 1)
    place(bpy, obj, scene.camera, transformed=True)
    bpy.ops.planet.refresh()
    shown = mesh_digest(chunk_objects(bpy, obj))
    assert bpy.ops.planet.bake(source=source, level=2, frame_start=1, frame_end=3, frame_step=1,
                               split_levels=True) == {"FINISHED"}
    coll = obj.planet.converted_collection
    baked = [o for o in coll.objects if o.get("voxel_planet_baked") == obj.planet.uid]
    planet, _ = obj.planet.to_settings(render=source != "SHOWN")  # what it shows is the viewport's
    assert_in_band(obj, baked, planet)
    assert mesh_digest(chunk_objects(bpy, obj)) == shown  # the live chunks are left as they were


def test_a_chunk_left_from_another_voxel_size_keeps_its_place_in_a_region():
    """In the interface a switch of voxel size (a render's detail, then the viewport's again) shows old
    chunks until their replacements arrive: their region pieces put them where they were built."""
    from voxel_planets.core.chunks import chunk_origin_array
    from voxel_planets.core.regions import region_of, region_origin, region_pieces
    from voxel_planets.core.settings import PlanetSettings
    from voxel_planets.gpu.reference import ReferenceBackend

    old = PlanetSettings(radius=300.0, voxel_size=2.0)
    new = PlanetSettings(radius=300.0, voxel_size=8.0)
    key = next(k for k in ((0, x, 0, 0) for x in range(-20, 20))
               if ReferenceBackend().generate([k], old)[0].triangle_count)
    (mesh,) = ReferenceBackend().generate([key], old)
    (piece,) = region_pieces([mesh], new)
    placed = region_origin(region_of(key), new.voxel_size) + piece.positions.astype(np.float64)
    built = chunk_origin_array(key).astype(np.float64) * old.voxel_size + mesh.positions
    assert np.abs(placed - built).max() < 1e-3
