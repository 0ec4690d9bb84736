"""The artist's side: presets with distinct looks, a gradient that recolours without regenerating,
the ocean, and panels that draw."""

import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import Recorder, chunk_objects, ext, make_camera, make_planet, mesh_digest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools.render_presets import PRESETS, preset_file, render_preset  # noqa: E402


def planet_pixels(path):
    from PIL import Image

    rgb = np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0
    lit = rgb.sum(axis=2) > 0.06  # the planet: everything brighter than the black background
    return rgb[lit]


def chroma(rgb):
    rgb = np.atleast_2d(rgb)
    return rgb / np.maximum(rgb.sum(axis=1, keepdims=True), 1e-6)


@pytest.fixture(scope="module")
def preset_renders(installed, bpy_session, tmp_path_factory):
    import bpy

    material = ext(installed, "material.surface")
    out = tmp_path_factory.mktemp("presets")
    renders = Renders()
    for name in PRESETS:
        path = out / f"{name}.png"
        planet = render_preset(name, path, size=128, samples=4)
        props = planet.planet
        renders[name] = (planet_pixels(path), props.gradient, tuple(props.ocean_color)[:3] if props.ocean else None)
        props.surface_style = "GRADIENT"  # the biome presets too: the gradient is one click away
        material.set_gradient(material.surface_material(planet), [(0.0, (0.03, 0.8, 0.03, 1.0))])
        bpy.context.scene.render.filepath = str(out / f"{name} green.png")
        bpy.ops.render.render(write_still=True)
        renders.green[name] = planet_pixels(out / f"{name} green.png")
    return renders


class Renders(dict):
    def __init__(self):
        super().__init__()
        self.green = {}


def test_shipped_presets_are_installed_for_the_preset_menu(installed, bpy_session):
    for name in PRESETS:
        assert preset_file(name).is_file()


@pytest.mark.render
def test_each_preset_renders_a_distinct_look_from_its_own_gradient(preset_renders):
    means = {name: pixels.mean(axis=0) for name, (pixels, _, _) in preset_renders.items()}
    for name, (pixels, _, _) in preset_renders.items():
        assert len(pixels) > 128 * 128 * 0.15, name  # the planet fills a good part of the frame
    names = list(means)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert np.abs(means[a] - means[b]).max() > 0.05, (a, b, means[a], means[b])
    # The colours come from the gradient: re-rendered with an all-green ramp (nothing regenerated), every
    # preset turns green where its land shows.
    for name, (pixels, _, _) in preset_renders.items():
        green = preset_renders.green[name]
        # The greenest twentieth: land (Earth-like's sea and clouds cover most of its disc). Light the
        # air scatters twice (Add's two volume bounces) veils the land a little: Earth-like's shift
        # is 0.09 with them, 0.1 and more without.
        shift = np.quantile(chroma(green)[:, 1], 0.95) - np.quantile(chroma(pixels)[:, 1], 0.95)
        assert shift > 0.08, (name, shift)


def test_editing_the_gradient_and_ocean_leaves_meshes_untouched(scene, installed, bpy_session):
    bpy = bpy_session
    material = ext(installed, "material.surface")
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 450))
    bpy.ops.planet.refresh()
    stream = ext(installed, "schedule.stream").existing_stream(obj.planet.uid)
    meshes_before = dict(stream.chunks)
    digest = mesh_digest(chunk_objects(bpy, obj))
    mat = material.surface_material(obj)
    ramp = material.gradient_node(mat).color_ramp
    ramp.elements[0].color = (1, 0, 0, 1)
    mat.node_tree.nodes[material.HEIGHT_RANGE].inputs["From Max"].default_value = 0.5
    obj.planet.gradient = "LAVA"
    obj.planet.ocean = True
    obj.planet.ocean_level = 5.0
    bpy.context.view_layer.update()
    assert mesh_digest(chunk_objects(bpy, obj)) == digest
    assert stream.chunks == meshes_before  # same mesh objects: nothing was regenerated
    assert tuple(ramp.elements[0].color)[:3] == pytest.approx((0.90, 0.25, 0.02), abs=1e-3)  # LAVA stops
    ocean = ext(installed, "material.ocean").ocean_object(obj)
    assert ocean is not None and ocean.scale[0] == pytest.approx(305.0)
    obj.planet.ocean = False
    assert ext(installed, "material.ocean").ocean_object(obj) is None
    assert not [m for m in bpy.data.meshes if m.users == 0]


def test_saving_a_user_preset(scene, installed, bpy_session):
    bpy = bpy_session
    make_planet(bpy, seed=4242)
    assert bpy.ops.planet.preset_add(name="My World") == {"FINISHED"}
    saved = list(preset_file("My World").parent.glob("My*World.py"))  # Blender may clean up the name
    assert len(saved) == 1
    text = saved[0].read_text()
    assert "planet.seed = 4242" in text and "planet.caves" in text


def test_every_panel_draws(scene, installed, bpy_session):
    bpy = bpy_session
    panels = sys.modules[f"{installed.__name__}.panels"]
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 450))
    bpy.ops.planet.refresh()
    drawn = set()
    for cls in panels.classes:
        if not cls.poll(bpy.context):
            continue
        fake = type("Panel", (), {})()
        fake.layout = Recorder(bpy)
        cls.draw(fake, bpy.context)
        assert fake.layout.calls, cls.__name__
        if hasattr(cls, "draw_header"):  # a layer's or the ocean's toggle in its header
            fake.layout = Recorder(bpy)
            cls.draw_header(fake, bpy.context)
            assert [c for c in fake.layout.calls if c[0] == "prop"], cls.__name__
        drawn.add(cls.__name__)
    assert {"VIEW3D_PT_planet", "VIEW3D_PT_planet_surface", "OBJECT_PT_planet_layers",
            "OBJECT_PT_planet_layer_caves", "VIEW3D_PT_planet_advanced"} <= drawn
    assert len(drawn) == 2 * len(panels.planet_panel.CONTENT)
    obj.select_set(False)
    bpy.context.view_layer.objects.active = None
    assert panels.VIEW3D_PT_planet_add.poll(bpy.context)
