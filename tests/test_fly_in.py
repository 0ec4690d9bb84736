"""Add Fly-in Camera: the scene camera keyed from orbit down to a few metres above the ground at the 3D
cursor, its height falling geometrically, its view turning from the planet to the horizon, and a
camera-path conversion that follows it."""

import math

import numpy as np
import pytest
from test_first_hour import small_planet


def keyed(bpy, scene, camera, obj, frames):
    """(planet-space location, forward) of the camera at each frame."""
    to_planet = obj.matrix_world.inverted()
    out = []
    for frame in frames:
        scene.frame_set(frame)
        m = camera.matrix_world
        forward = m.to_quaternion() @ __import__("mathutils").Vector((0.0, 0.0, -1.0))
        out.append((np.array(to_planet @ m.translation), np.array(to_planet.to_3x3() @ forward)))
    return out


def ground_below(scene, depsgraph, origin, direction, uid):
    """How far along the ray the planet's terrain is (through its air and clouds), or None."""
    start = origin.copy()
    for _ in range(8):
        hit, location, _, _, obj, _ = scene.ray_cast(depsgraph, start, direction)
        if not hit:
            return None
        if obj.get("voxel_planet_uid") == uid:
            return (location - origin).length
        start = location + direction * 1e-3
    return None


def test_a_fly_in_falls_geometrically_to_the_ground_at_the_cursor(factory_scene, installed, bpy_session):
    bpy = bpy_session
    from mathutils import Vector

    scene = factory_scene
    obj = small_planet(bpy, voxel_size=4.0)
    target = Vector((0.3, -0.5, 0.8)).normalized()
    scene.cursor.location = obj.matrix_world @ (target * obj.planet.radius)
    scene.frame_start, scene.frame_end = 1, 24
    assert bpy.ops.planet.fly_in_camera(end_height=2.0)  # over the scene's frame range == {"FINISHED"}
    camera = scene.camera
    path = keyed(bpy, scene, camera, obj, range(1, 25))
    up = np.array(target)
    radii = np.array([np.linalg.norm(p) for p, _ in path])
    assert all(abs(np.dot(p / np.linalg.norm(p), up) - 1.0) < 1e-6 for p, _ in path)  # straight over the target
    heights = radii - radii[-1] + 2.0
    ratios = heights[1:] / heights[:-1]
    assert np.all(ratios < 1.0) and np.ptp(ratios) < 1e-3  # geometric: each frame the same share lower
    assert heights[0] == pytest.approx(2.0 * obj.planet.radius, rel=1e-3)
    first, last = path[0][1], path[-1][1]
    assert np.dot(first, up) == pytest.approx(-1.0, abs=1e-6)  # from orbit it looks at the planet
    pitch = math.degrees(math.asin(np.dot(last, up)))
    assert pitch == pytest.approx(-5.0, abs=0.1)  # at the end, toward the horizon
    # At the last frame the ground the render shows lies the end height below the camera.
    scene.frame_set(24)  # background mode: builds the frame's LOD around the camera
    depsgraph = bpy.context.evaluated_depsgraph_get()
    eye = camera.matrix_world.translation
    down = (obj.matrix_world.to_3x3() @ Vector(-up)).normalized()
    below = ground_below(scene, depsgraph, eye, down, obj.planet.uid)
    assert below == pytest.approx(2.0, abs=0.05), below


def test_a_fly_in_over_the_sea_ends_above_the_water(factory_scene, installed, bpy_session):
    """Where the ground under the cursor is sea floor, the fall ends the end height above the sea's
    surface: under it the camera would see only water."""
    bpy = bpy_session
    from mathutils import Vector

    scene = factory_scene
    obj = small_planet(bpy, ocean=True, ocean_level=60.0)  # above the highest land: sea everywhere
    scene.cursor.location = obj.matrix_world @ (Vector((0.2, 0.4, 0.9)).normalized() * obj.planet.radius)
    scene.frame_start, scene.frame_end = 1, 12
    assert bpy.ops.planet.fly_in_camera(end_height=3.0) == {"FINISHED"}
    (last, forward), = keyed(bpy, scene, scene.camera, obj, [12])
    assert np.linalg.norm(last) == pytest.approx(obj.planet.radius + 60.0 + 3.0, abs=1e-3)


def test_a_camera_path_conversion_follows_the_fly_in(factory_scene, installed, bpy_session):
    bpy = bpy_session
    from mathutils import Vector

    scene = factory_scene
    obj = small_planet(bpy, voxel_size=8.0)
    scene.cursor.location = obj.matrix_world @ (Vector((0.0, 0.0, 1.0)) * obj.planet.radius)
    assert bpy.ops.planet.fly_in_camera(frame_start=1, frame_end=12, end_height=5.0, new_camera=True) == {"FINISHED"}
    assert scene.camera.name.startswith("Fly-in Camera")
    assert bpy.ops.planet.bake(source="CAMERA_PATH", frame_start=1, frame_end=12, frame_step=3,
                               split_levels=True) == {"FINISHED"}
    levels = {o.name.rsplit(" L", 1)[-1] for o in obj.planet.converted_collection.objects
              if o.get("voxel_planet_baked") == obj.planet.uid}
    assert "0" in levels and len(levels) >= 2  # the fine chunks the ground frame needs, and coarser ones


def test_bad_fly_in_settings_say_which_field(factory_scene, installed, bpy_session):
    bpy = bpy_session
    small_planet(bpy)
    before = len(bpy.data.objects)
    with pytest.raises(RuntimeError, match="'End' must come after 'Start'"):
        bpy.ops.planet.fly_in_camera(frame_start=10, frame_end=5)
    with pytest.raises(RuntimeError, match="'Start Altitude' must be above 'End Height'"):
        bpy.ops.planet.fly_in_camera(frame_start=1, frame_end=5, start_altitude=0.001, end_height=50.0)
    assert len(bpy.data.objects) == before


def test_the_ground_is_the_highest_crossing_of_the_ray():
    from voxel_planets.core.fly_in import column_keys, highest_hit

    up = np.array([0.0, 0.0, 1.0])
    # Two floors over the ray (a cave's roof and its floor) and one beside it.
    quad = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], np.float64)
    positions = np.concatenate([quad + [0, 0, 90], quad + [0, 0, 100], quad + [5, 0, 120]])
    triangles = np.arange(9).reshape(3, 3)
    assert highest_hit(up, positions, triangles) == pytest.approx(100.0)
    assert highest_hit(up, positions[:3] + [5, 0, 0], triangles[:1]) is None
    keys = column_keys(up, 80.0, 130.0, voxel_size=1.0)  # 16-unit chunks, the ray on their corner
    assert {k[3] for k in keys} == {4, 5, 6, 7, 8}  # 80 lies on a border: the chunk below counts too
    assert {k[1] for k in keys} == {k[2] for k in keys} == {-1, 0} and all(k[0] == 0 for k in keys)


def test_a_fly_in_path_refuses_what_cannot_fall():
    from voxel_planets.core.fly_in import fly_in_path

    with pytest.raises(ValueError, match="start altitude must be above the end height"):
        fly_in_path((0, 0, 1), 100.0, 2.0, 5.0, 0.0, 10)
    with pytest.raises(ValueError, match="at least two frames"):
        fly_in_path((0, 0, 1), 100.0, 50.0, 5.0, 0.0, 1)
    path = fly_in_path((0, 0, 1), 100.0, 1000.0, 1.0, 0.0, 4, ahead=(0, 0, 1))  # `ahead` along `up`
    assert all(abs(np.linalg.norm(f) - 1.0) < 1e-12 for _, f in path) and path[-1][0][2] == pytest.approx(101.0)


def test_toward_relief_faces_the_hill_over_the_horizon(factory_scene, installed, bpy_session):
    """A sculpted hill 60 units from the end of a fall on a near-flat planet: Toward Relief (the
    default) ends the fall looking at it, whatever way the scene camera faced."""
    bpy = bpy_session
    from mathutils import Vector

    scene = factory_scene
    obj = small_planet(bpy, voxel_size=4.0, amplitude=2.0)
    up = Vector((0.0, 0.0, 1.0))
    toward = Vector((0.6, -0.8, 0.0))  # the hill's heading from the end point
    hill = (up * math.cos(60.0 / 300.0) + toward * math.sin(60.0 / 300.0)) * 300.0
    assert bpy.ops.planet.stamp("EXEC_DEFAULT", mode="ADD", source="POINT", location=obj.matrix_world @ hill,
                                radius=30.0, strength=1.0, blend=0.0) == {"FINISHED"}
    scene.cursor.location = obj.matrix_world @ (up * 300.0)
    scene.camera.rotation_euler = (math.radians(80.0), 0.0, math.radians(20.0))  # faces away from the hill
    to_planet = obj.matrix_world.inverted().to_3x3()

    def heading_at_the_end():
        scene.frame_set(10)
        forward = to_planet @ (scene.camera.matrix_world.to_quaternion() @ Vector((0.0, 0.0, -1.0)))
        return (forward - up * forward.dot(up)).normalized()

    assert bpy.ops.planet.fly_in_camera(frame_start=1, frame_end=10, end_height=2.0, facing="CAMERA",
                                        new_camera=True) == {"FINISHED"}
    assert math.degrees(heading_at_the_end().angle(toward)) > 45.0  # the camera's own heading
    assert bpy.ops.planet.fly_in_camera(frame_start=1, frame_end=10, end_height=2.0) == {"FINISHED"}
    assert math.degrees(heading_at_the_end().angle(toward)) < 360.0 / 16


def test_the_relief_scan_picks_the_farthest_ground_that_shows():
    from voxel_planets.core.fly_in import relief_points, relief_view

    radius, eye = 1000.0, 2.0
    headings, directions = relief_points((0, 0, 1), radius, eye)
    ground = np.full(directions.shape[:2], radius)
    ground[3, 2] = radius + 5.0  # a near knoll one way
    ground[9, -3] = radius + 400.0  # a far mountain another
    ground[12, -1] = radius + 1.0  # far ground below the horizon: hidden
    heading, distance, angle = relief_view((0, 0, 1), directions, ground, radius + eye)
    assert heading == 9 and distance > 200.0 and angle > -np.arccos(radius / (radius + eye))  # over the horizon
    ground[:, :] = np.nan
    assert relief_view((0, 0, 1), directions, ground, radius + eye)[1] == -1.0  # nothing found: nothing shown
