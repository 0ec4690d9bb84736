"""Random settings, as a curious artist drags them: every numeric setting the panel shows gets a random
value within its soft range. No exception escapes, each refresh ends with geometry or a clear report
naming a field, a refresh too long for the round is cancelled with the planet as it was, and nothing
is left behind."""

import time

import numpy as np
import pytest
from helpers import chunk_objects, ext, mesh_digest, orphan_meshes

ROUNDS = 30
ROUND_BUDGET_S = 3.0  # a refresh still generating after this is cancelled, as Esc would


def panel_numbers(props):
    """The numeric settings an artist can drag: not hidden, not read-only, with a soft range."""
    ours = type(props).__annotations__
    return [prop for prop in props.bl_rna.properties
            if prop.identifier in ours and prop.type in {"FLOAT", "INT"} and not prop.is_hidden
            and not prop.is_readonly and not prop.array_length]


def test_every_numeric_setting_has_a_soft_range_a_drag_stays_useful_in(factory_scene, installed, bpy_session):
    bpy = bpy_session
    bpy.ops.planet.add(generate=False)
    props = bpy.context.active_object.planet
    for prop in panel_numbers(props):
        assert -1e9 < prop.soft_min < prop.soft_max < 1e9, (prop.identifier, prop.soft_min, prop.soft_max)
    ours = type(props).__annotations__  # Blender's own (name, rna_type) are not the panel's
    labels = [p.name for p in props.bl_rna.properties if not p.is_hidden and p.identifier in ours]
    assert len(labels) == len(set(labels)), sorted(n for n in labels if labels.count(n) > 1)


@pytest.mark.slow
def test_random_settings_never_break_the_planet(factory_scene, installed, bpy_session):
    bpy = bpy_session
    refresh = ext(installed, "scene.refresh")
    live = ext(installed, "scene.live")
    rng = np.random.default_rng(2026)
    bpy.ops.planet.add(radius=300.0, generate=False, frame_camera=False)
    obj = bpy.context.active_object
    numbers = panel_numbers(obj.planet)
    outcomes = {"built": 0, "empty": 0, "refused": 0, "cancelled": 0}
    for _ in range(ROUNDS):
        for prop in numbers:
            if prop.type == "INT":
                value = int(rng.integers(prop.soft_min, prop.soft_max + 1))
            else:
                value = float(rng.uniform(prop.soft_min, prop.soft_max))
            setattr(obj.planet, prop.identifier, value)
        shown = mesh_digest(chunk_objects(bpy, obj))
        error = live.settings_error(obj)
        if error is not None:  # what the panel shows instead of a refresh
            assert "'" in error, error  # names the field as the panel labels it
            try:
                bpy.ops.planet.refresh()
            except RuntimeError as exc:
                assert "Invalid planet settings" in str(exc)
            else:
                raise AssertionError(f"refresh ran with bad settings: {error}")
            outcomes["refused"] += 1
        else:
            build = refresh.BackgroundBuild(obj, factory_scene)
            until = time.perf_counter() + ROUND_BUDGET_S
            while not build.finished() and time.perf_counter() < until:
                time.sleep(0.01)
            if build.finished():
                report = refresh.refresh_planet(obj, factory_scene, prepared=build.meshes())
                if report.triangles:
                    assert chunk_objects(bpy, obj)
                    outcomes["built"] += 1
                else:  # the camera sits deep inside (or far outside) what Max Levels reaches: said so
                    assert "No surface to show" in report.message() and "'Max Levels'" in report.message()
                    outcomes["empty"] += 1
            else:
                build.cancel()
                assert mesh_digest(chunk_objects(bpy, obj)) == shown  # the planet as it was
                outcomes["cancelled"] += 1
        assert not orphan_meshes(bpy)
        assert not [c for c in bpy.data.collections if c.users == 0]
    assert outcomes["built"] >= 3, outcomes  # the rounds reach every outcome, not only refusals
    print(outcomes)
