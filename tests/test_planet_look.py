"""The planet's look: biomes, the depth-tinted sea, the bump, the atmosphere and the clouds. Each one on
and off changes what it should and nothing else (never a mesh); renders are measured by pixel
statistics over regions found from the geometry (the ray through each pixel)."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import chunk_objects, ext, make_camera, make_planet, mesh_digest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import look_measures as measure  # noqa: E402
from tools import render_scene  # noqa: E402

# A small planet with the default planet's proportions (relief a few % of the radius, continents).
LOOK = dict(radius=600.0, voxel_size=8.0, amplitude=14.0, frequency=1 / 240, octaves=5, min_height=0.1,
            continents=True, continent_frequency=1 / 900, continent_threshold=0.1, ocean_depth=8.0, ridges=True,
            ridge_height=5.0, erosion=True, atmosphere=True, clouds=True, rings=2)


def look_planet(bpy, **settings):
    obj = make_planet(bpy, **{**LOOK, **settings})
    scene = bpy.context.scene
    cam = make_camera(bpy, (0.0, -4 * obj.planet.radius, 0.0))
    cam.data.clip_end = 1e5
    if "Sun" not in scene.objects:
        render_scene.add_sun(scene, (0, 0, 0), energy=4.0).name = "Sun"
    render_scene.plain_world(scene, (0, 0, 0, 1))
    render_scene.film(scene)
    scene.render.resolution_x = scene.render.resolution_y = 96
    return obj, cam


def test_look_edits_change_no_mesh_and_leave_no_stray_data(scene, installed, bpy_session):
    bpy = bpy_session
    obj, _ = look_planet(bpy)
    bpy.ops.planet.refresh()
    props = obj.planet
    stream = ext(installed, "schedule.stream").existing_stream(props.uid)
    meshes_before, digest = dict(stream.chunks), mesh_digest(chunk_objects(bpy, obj))
    assert props.atmosphere_object is not None and props.clouds_object is not None  # on by default
    edits = [("atmosphere", False), ("clouds", False), ("atmosphere", True), ("clouds", True),
             ("atmosphere_style", "RIM"), ("atmosphere_thickness", 0.06), ("atmosphere_density", 2.0),
             ("cloud_coverage", 0.6), ("cloud_seed", 9), ("surface_style", "GRADIENT"), ("surface_style", "BIOMES"),
             ("polar_caps", 1.0), ("snow_line", 0.5), ("moisture", 0.2), ("detail_strength", 0.0),
             ("detail_size", 10.0), ("shelf_depth", 0.4)]
    for name, value in edits:
        setattr(props, name, value)
        assert getattr(props, name) == (pytest.approx(value) if isinstance(value, float) else value), name
    bpy.context.view_layer.update()
    assert mesh_digest(chunk_objects(bpy, obj)) == digest
    assert stream.chunks == meshes_before  # nothing regenerated
    air = props.atmosphere_object
    assert air.scale[0] == pytest.approx(600.0 * 1.06) and air.parent == obj
    props.atmosphere = props.clouds = False
    assert props.atmosphere_object is None and props.clouds_object is None
    assert not [m for m in bpy.data.meshes if m.users == 0]


def test_each_engine_gets_its_own_atmosphere(scene, installed, bpy_session):
    bpy = bpy_session
    obj, _ = look_planet(bpy)
    bpy.ops.planet.refresh()
    props = obj.planet
    tree = props.atmosphere_material.node_tree

    def shading(engine):
        out = tree.get_output_node(engine)
        return {socket: out.inputs[socket].links[0].from_node.type if out.inputs[socket].links else None
                for socket in ("Surface", "Volume")}

    assert shading("CYCLES") == {"Surface": None, "Volume": "ADD_SHADER"}
    assert shading("EEVEE") == {"Surface": "MIX_SHADER", "Volume": None}  # the rim
    props.atmosphere_style = "VOLUME"
    assert shading("EEVEE") == shading("CYCLES") == {"Surface": None, "Volume": "ADD_SHADER"}
    props.atmosphere_style = "RIM"
    assert shading("EEVEE") == shading("CYCLES") == {"Surface": "MIX_SHADER", "Volume": None}
    # Density per Blender unit falls with the radius: the optical depth across the air stays the same.
    density = tree.nodes["Density"].outputs[0].default_value
    props.radius = 1200.0
    assert tree.nodes["Density"].outputs[0].default_value == pytest.approx(density / 2, rel=1e-5)


@pytest.mark.render
def test_the_rim_air_seen_from_the_ground_is_a_sunlit_blue_sky(scene, installed, bpy_session, tmp_path):
    """The rasteriser's air (EEVEE's, or Style: Rim in Cycles, which renders the same surface): from
    inside the shell its inside is the air's colour lit through by the sun, not the black of space; from
    outside it is the rim it was."""
    bpy = bpy_session
    from mathutils import Vector

    obj, cam = look_planet(bpy, clouds=False)
    props = obj.planet
    props.atmosphere_style = "RIM"
    up = Vector((0.0, 0.0, 1.0))
    top = props.to_settings()[0].outer_radius
    eye = up * (top + 2.0)  # above the highest ground, inside the air
    measure.aim(scene, cam, tuple(eye), tuple(eye + Vector((1.0, 0.0, 0.6))), lens=30.0)
    scene.objects["Sun"].rotation_euler = (-(up + Vector((0.0, 0.4, 0.0))).normalized()).to_track_quat(
        "-Z", "Y").to_euler()  # high in the sky
    bpy.ops.planet.refresh()
    origins, dirs = measure.pixel_rays(scene, cam)
    _, ground, _ = measure.sphere_hits(origins, dirs, top)
    sky = ~ground
    assert sky.sum() > 500
    picture, _ = measure.render(scene, tmp_path / "inside.png", 4, denoise=False)
    r, g, b = picture[sky].mean(axis=0)
    assert b > 1.3 * r and picture[sky].mean() > 0.1, (r, g, b)  # blue and lit
    props.atmosphere = False
    bare, _ = measure.render(scene, tmp_path / "bare.png", 4, denoise=False)
    assert bare[sky].mean() < 0.02  # without air: space
    props.atmosphere = True
    measure.aim(scene, cam, (0.0, -4 * 600.0, 0.0))  # from outside: the rim, the disc seen through it
    outside, _ = measure.render(scene, tmp_path / "outside.png", 4, denoise=False)
    origins, dirs = measure.pixel_rays(scene, cam)
    _, disc, _ = measure.sphere_hits(origins, dirs, props.radius)
    _, shell, _ = measure.sphere_hits(origins, dirs, props.atmosphere_object.scale[0])
    assert outside[~shell].mean() < 0.02 and outside[disc].mean() > 0.1  # space around, the ground lit


def test_haze_scatters_grey_near_the_ground_with_the_same_depth_at_any_radius(scene, installed, bpy_session):
    """The air scatters per color (λ⁻⁴) and the haze grey, in one closure; the haze's density per
    Blender unit gives it a vertical optical depth of HAZE_DEPTH_PER_UNIT per unit of Haze, at any
    radius. An atmosphere made before the haze is rebuilt with it, its settings kept."""
    bpy = bpy_session
    atmosphere = ext(installed, "material.atmosphere")
    obj, _ = look_planet(bpy)
    props = obj.planet
    tree = props.atmosphere_material.node_tree
    assert props.atmosphere_haze == 0.0 and tree.nodes[atmosphere.HAZE_DENSITY].outputs[0].default_value == 0.0
    props.atmosphere_haze = 0.5
    shell = props.radius * props.atmosphere_thickness
    want = 0.5 * atmosphere.HAZE_DEPTH_PER_UNIT / (atmosphere._haze_depth(props.atmosphere_falloff) * shell)
    assert tree.nodes[atmosphere.HAZE_DENSITY].outputs[0].default_value == pytest.approx(want, rel=1e-5)
    h = np.linspace(0.0, 1.0, 20001)  # the profile's integral, numerically: the depth asked for
    f = props.atmosphere_falloff
    edge = math.exp(-1.0 / f)
    profile = np.maximum((np.exp(-h / f) - edge) / (1.0 - edge), 0.0) ** atmosphere.HAZE_PROFILE_POWER
    depth = 0.5 * (profile[:-1] + profile[1:]).sum() * (h[1] - h[0]) * shell * want  # trapezoids
    assert depth == pytest.approx(0.5 * atmosphere.HAZE_DEPTH_PER_UNIT, rel=0.02)
    props.radius *= 2.0
    assert tree.nodes[atmosphere.HAZE_DENSITY].outputs[0].default_value == pytest.approx(want / 2, rel=1e-5)
    tree.nodes.remove(tree.nodes[atmosphere.HAZE_DENSITY])  # as an atmosphere made before the haze
    props.atmosphere_density = 1.2
    tree = props.atmosphere_material.node_tree
    assert atmosphere.HAZE_DENSITY in tree.nodes
    assert tree.nodes[atmosphere.DENSITY].outputs[0].default_value == pytest.approx(1.2 / (2 * shell), rel=1e-5)


def limb_regions(scene, cam, obj, planet):
    origins, dirs = measure.pixel_rays(scene, cam)
    _, hit, closest = measure.sphere_hits(origins, dirs, planet.radius)
    sun = np.array(scene.objects["Sun"].matrix_world.to_3x3().col[2])
    nearest = origins - dirs * np.einsum("...i,...i->...", origins, dirs)[..., None]
    lit = np.einsum("...i,i->...", nearest, sun) > 0
    shell = planet.radius * obj.planet.atmosphere_thickness
    annulus = (closest > planet.outer_radius + 2.0) & (closest < planet.radius + 0.7 * shell) & lit
    return annulus, hit & (closest < 0.3 * planet.radius)


@pytest.mark.render
def test_the_air_glows_blue_at_the_limb(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj, cam = look_planet(bpy, clouds=False, atmosphere_thickness=0.1)  # thick enough for 128 pixels
    scene.render.resolution_x = scene.render.resolution_y = 128
    measure.aim(scene, cam, (1700.0, -800.0, 700.0), lens=50.0)
    planet, _ = obj.planet.to_settings(render=True)
    annulus, centre = limb_regions(scene, cam, obj, planet)
    assert annulus.sum() > 20 and centre.sum() > 20
    on, _ = measure.render(scene, tmp_path / "on.png", 8)
    obj.planet.atmosphere = False
    off, _ = measure.render(scene, tmp_path / "off.png", 8)
    limb = on[annulus].mean(axis=0)
    assert limb[2] / limb[0] >= 1.3, limb  # Rayleigh: blue scatters most
    gain = limb[2] - off[annulus].mean(axis=0)[2]
    assert gain > 0.05  # the glow is the air's
    # Seen edge-on the light crosses far more air than straight down: the limb gains more blue.
    assert gain > on[centre].mean(axis=0)[2] - off[centre].mean(axis=0)[2]


@pytest.mark.render
def test_cloud_cover_follows_the_coverage_and_clouds_cast_shadows(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj, cam = look_planet(bpy, atmosphere=False, cloud_scale=12.0)  # small systems: a fair sample in one view
    props = obj.planet
    measure.aim(scene, cam, (0.0, -4 * 600.0, 0.0))
    bpy.ops.planet.refresh()
    clouds = props.clouds_object
    origins, dirs = measure.pixel_rays(scene, cam)
    _, hit, closest = measure.sphere_hits(origins, dirs, clouds.scale[0])
    middle = hit & (closest < 0.7 * clouds.scale[0])  # where the shell faces the camera
    shares = {}
    for coverage in (0.3, 0.6):
        props.cloud_coverage = coverage
        mask = measure.value_render(scene, props.clouds_material, "Cloud Mask", tmp_path / f"cover{coverage}.png",
                                    hide=[props.ocean_object])
        shares[coverage] = float((mask[middle] > 0.5 * props.cloud_opacity).mean())
    for coverage, share in shares.items():
        assert abs(share - coverage) < 0.12, shares
    # Shadows: the clouds hidden from the camera still darken the ground they shade.
    props.cloud_coverage = 0.5
    clouds.visible_camera = False
    shaded, _ = measure.render(scene, tmp_path / "shaded.png", 8)
    props.clouds = False
    clear, _ = measure.render(scene, tmp_path / "clear.png", 8)
    _, ground, _ = measure.sphere_hits(origins, dirs, 600.0)
    assert shaded[ground].mean() < 0.85 * clear[ground].mean()


@pytest.mark.render
def test_biomes_put_snow_at_the_poles_and_not_on_equatorial_lowlands(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj, cam = look_planet(bpy, clouds=False, atmosphere=False, continent_threshold=-0.3)  # mostly land
    props = obj.planet
    planet, _ = props.to_settings(render=True)
    shares = {}
    for name, eye, band in (("pole", (30.0, -30.0, 1600.0), lambda lat: np.abs(lat) > math.radians(70)),
                            ("equator", (1600.0, -300.0, 0.0), lambda lat: np.abs(lat) < math.radians(30))):
        measure.aim(scene, cam, eye)
        bpy.ops.planet.refresh()
        snow = measure.mask_render(scene, obj, "Snow Mask", tmp_path / f"{name}.png") > 0.5
        origins, dirs = measure.pixel_rays(scene, cam)
        points, hit, _ = measure.sphere_hits(origins, dirs, planet.radius + props.ocean_level)
        lat, land, height = measure.surface_classes(points, hit, planet, props.ocean_level)
        region = land & band(lat) & (height < 0.7)
        assert region.sum() > 30, name
        shares[name] = float(snow[region].mean())
    assert shares["pole"] >= 0.8 and shares["equator"] <= 0.02, shares


@pytest.mark.render
def test_the_sea_is_blue_and_deepens_darker(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj, cam = look_planet(bpy, clouds=False, atmosphere=False)
    props = obj.planet
    planet, _ = props.to_settings(render=True)
    measure.aim(scene, cam, (1600.0, -300.0, 300.0))
    picture, _ = measure.render(scene, tmp_path / "sea.png", 8)
    origins, dirs = measure.pixel_rays(scene, cam)
    points, hit, _ = measure.sphere_hits(origins, dirs, planet.radius + props.ocean_level)
    _, land, height = measure.surface_classes(points, hit, planet, props.ocean_level)
    sun = np.array(scene.objects["Sun"].matrix_world.to_3x3().col[2])
    lit = np.einsum("...i,i->...", points, sun) > 0.3 * planet.radius
    sea = hit & ~land & lit
    r, g, b = picture[sea].mean(axis=0)
    assert b > g > r, (r, g, b)
    depth = -height[sea]
    shallow, deep = depth < np.quantile(depth, 0.3), depth > np.quantile(depth, 0.7)
    assert picture[sea][shallow].sum(axis=1).mean() > picture[sea][deep].sum(axis=1).mean()


@pytest.mark.render
def test_the_bump_adds_detail_finer_than_the_voxels(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj, cam = look_planet(bpy, clouds=False, atmosphere=False, ocean=False)
    props = obj.planet
    ground = np.array([0.6, -0.8, 0.0]) * 610.0
    eye = ground * 1.18 + np.array([0.0, 0.0, 60.0])
    measure.aim(scene, cam, tuple(eye), tuple(ground), lens=30.0)
    bpy.ops.planet.refresh()
    lum = {}
    strength = props.detail_strength
    for on in (True, False):
        props.detail_strength = strength if on else 0.0
        picture, _ = measure.render(scene, tmp_path / f"bump{on}.png", 16, denoise=False)
        lum[on] = picture @ np.array([0.2126, 0.7152, 0.0722])
    origins, dirs = measure.pixel_rays(scene, cam)
    _, hit, _ = measure.sphere_hits(origins, dirs, 600.0)
    inner = hit[1:-1, 1:-1]
    ratio = measure.laplacian(lum[True])[inner].mean() / measure.laplacian(lum[False])[inner].mean()
    assert ratio >= 1.5, ratio


@pytest.mark.render
def test_ground_detail_textures_the_ground_near_the_camera_and_fades_far_away(scene, installed, bpy_session,
                                                                             tmp_path):
    """Ground Detail adds texture finer than the mesh's bump where the camera is close, and nothing a
    planet seen whole would show (it fades with the pixel's size, so nothing shimmers)."""
    bpy = bpy_session
    obj, cam = look_planet(bpy, clouds=False, atmosphere=False, ocean=False)
    props = obj.planet
    from mathutils import Vector

    up = Vector((0.6, -0.8, 0.0))
    measure.aim(scene, cam, tuple(up * 700.0))
    bpy.ops.planet.refresh()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    found, ground, *_ = scene.ray_cast(depsgraph, up * 700.0, -up)  # the terrain's top under the eye
    assert found
    ahead = up.orthogonal().normalized()
    measure.aim(scene, cam, tuple(ground + up * 3.0), tuple(ground + ahead * 12.0), lens=30.0)  # 3 units up
    to_sun = (up + ahead.cross(up) * 0.8).normalized()  # high and to the side, over this ground
    scene.objects["Sun"].rotation_euler = (-to_sun).to_track_quat("-Z", "Y").to_euler()
    bpy.ops.planet.refresh()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    origins, dirs = measure.pixel_rays(scene, cam)
    hit = np.array([[scene.ray_cast(depsgraph, Vector(o), Vector(d), distance=60.0)[0] for o, d in zip(row_o, row_d)]
                    for row_o, row_d in zip(origins, dirs)])  # the ground within 60 units
    lum = {}
    for amount in (1.0, 0.0):
        props.ground_detail = amount
        picture, _ = measure.render(scene, tmp_path / f"near{amount}.png", 16, denoise=True)
        lum[amount] = picture @ np.array([0.2126, 0.7152, 0.0722])
    inner = hit[1:-1, 1:-1]
    energy = {amount: (measure.laplacian(lum[amount])[inner] ** 2).mean() for amount in lum}  # high frequencies
    ratio = energy[1.0] / energy[0.0]
    assert ratio >= 1.5, ratio
    measure.aim(scene, cam, (0.0, -8 * 600.0, 0.0))
    bpy.ops.planet.refresh()
    far = {}
    for amount in (1.0, 0.0):
        props.ground_detail = amount
        far[amount], _ = measure.render(scene, tmp_path / f"far{amount}.png", 4, denoise=False)
    assert np.abs(far[1.0] - far[0.0]).max() * 255 < 1.0  # from afar: the same picture


def test_a_conversion_carries_the_air_clouds_and_sea(scene, installed, bpy_session):
    bpy = bpy_session
    obj, _ = look_planet(bpy)
    bpy.ops.planet.refresh()
    props = obj.planet
    props.ground_detail = 0.7
    assert bpy.ops.planet.bake(source="SHOWN") == {"FINISHED"}
    baked = props.converted_collection.objects
    names = {o.name.removeprefix(f"{obj.name} Mesh ").split(".")[0] for o in baked}
    assert {"Ocean", "Atmosphere", "Clouds"} <= names, names
    live = {props.ocean_material, props.atmosphere_material, props.clouds_material, props.surface_material}
    for o in baked:
        assert o.parent is None and not set(o.data.materials) & live  # copies: the planet's edits don't reach them
        for mat in o.data.materials:
            assert all(n.object is None for n in mat.node_tree.nodes if n.type == "TEX_COORD")
    ground = [m for o in baked for m in o.data.materials if m and "Ground Detail" in m.node_tree.nodes]
    assert ground and all(m.node_tree.nodes["Ground Detail"].outputs[0].default_value == pytest.approx(0.7)
                          for m in ground)  # the surface's copy carries its ground detail
    assert all(s.hide_render for s in (props.ocean_object, props.atmosphere_object, props.clouds_object))
    bpy.ops.planet.restore()
    assert not any(s.hide_render for s in (props.ocean_object, props.atmosphere_object, props.clouds_object))
    # Deleting the planet takes its live shells along and leaves the conversion whole.
    shells = [props.atmosphere_object.name, props.clouds_object.name, props.ocean_object.name]
    bpy.data.objects.remove(obj)
    bpy.context.view_layer.update()
    assert not [n for n in shells if n in bpy.data.objects]
    assert all(o.name in bpy.data.objects for o in baked)


def test_a_surface_material_from_before_the_biomes_keeps_its_gradient(scene, installed, bpy_session):
    bpy = bpy_session
    surface = ext(installed, "material.surface")
    obj, _ = look_planet(bpy)
    mat = surface.surface_material(obj)
    keep = {surface.GRADIENT, surface.HEIGHT_RANGE, surface.SLOPE_RANGE, surface.ROCK_MIX}
    for node in [n for n in mat.node_tree.nodes if n.name not in keep and n.type not in ("BSDF_PRINCIPLED",
                                                                                           "OUTPUT_MATERIAL")]:
        mat.node_tree.nodes.remove(node)  # what a file from before the biomes holds
    surface.set_gradient(mat, [(0.0, (0.9, 0.1, 0.1, 1.0)), (1.0, (0.1, 0.1, 0.9, 1.0))])
    before = surface.look_of(mat)
    assert obj.planet.surface_style == "GRADIENT"
    surface.upgrade_surface(obj)
    after = surface.look_of(mat)
    assert after["style"] == "GRADIENT" and after["ramp"] == before["ramp"] and after["rock"] == before["rock"]
    assert surface.STYLE in mat.node_tree.nodes and surface.SNOW_MASK in mat.node_tree.nodes
