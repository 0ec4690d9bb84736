"""The farm tests' and benchmark's scene: a small sculpted planet and a fly-in camera keyed by Add
Fly-in Camera, small Cycles frames, the chunk cache beside the .blend (as on a farm's shared
storage). Made through the installed extension's operators, as an artist makes it."""

from __future__ import annotations

import re
from pathlib import Path

FRAMES = 12
SIZE = (64, 36)


def save_fly_in(bpy, blend: Path, frames: int = FRAMES, size: tuple[int, int] = SIZE, samples: int = 4) -> None:
    """Write the fly-in scene to `blend` (a new file from the factory startup, its objects removed)."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.context.scene.objects):
        bpy.data.objects.remove(obj)
    assert bpy.ops.planet.add(radius=300.0, generate=False, add_sun=True, space_world=True) == {"FINISHED"}
    obj = bpy.context.active_object
    # The bare ground: the air's volume would make every frame's render the slow part of each task.
    for name, value in dict(voxel_size=8.0, amplitude=40.0, frequency=1 / 120, octaves=4, rings=2,
                            min_height=0.2, continents=False, ridges=False, erosion=False, atmosphere=False,
                            clouds=False).items():
        setattr(obj.planet, name, value)
    assert bpy.ops.planet.stamp(source="POINT", location=(0.0, 0.0, 300.0), radius=30.0) == {"FINISHED"}
    assert bpy.ops.planet.stamp(source="POINT", location=(120.0, 0.0, 280.0), radius=24.0,
                                mode="SUBTRACT") == {"FINISHED"}
    scene = bpy.context.scene
    scene.cursor.location = (0.0, 0.0, 330.0)
    scene.frame_start, scene.frame_end = 1, frames
    assert bpy.ops.planet.fly_in_camera(new_camera=True, start_altitude=1.5, end_height=20.0) == {"FINISHED"}
    scene.render.engine = "CYCLES"
    scene.cycles.samples, scene.cycles.use_denoising, scene.cycles.seed = samples, False, 0
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.planet_cache_folder = "//planet_cache"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))


def frame_pixels(bpy, path: Path):
    """A rendered frame's decoded pixels (float RGBA, flat): what two renders must agree on (their
    PNG files differ, by the dates they carry)."""
    import numpy as np

    image = bpy.data.images.load(str(path))
    try:
        return np.array(image.pixels[:], dtype=np.float32)
    finally:
        bpy.data.images.remove(image)


def cache_counts(farm, job_id: str) -> dict[str, list[int]]:
    """Per Worker, [chunks read from the disk cache, generated], from the lines its tasks' frames
    logged ("disk cache: N read, M generated")."""
    out: dict[str, list[int]] = {}
    for task in farm.tasks(job_id):
        counts = out.setdefault((task.get("worker") or {}).get("name", "?"), [0, 0])
        for read, made in re.findall(r"disk cache: (\d+) read, (\d+) generated", farm.task_log(task["id"])):
            counts[0] += int(read)
            counts[1] += int(made)
    return out


def render_settings(blend: Path, out: Path, chunk: int, frames: int = FRAMES) -> dict:
    """A render job's settings as Flamenco's Blender add-on would submit them (what its `eval`s give)."""
    return {"frames": f"1-{frames}", "chunk_size": chunk, "render_output_root": str(out.parent),
            "add_path_components": 0, "render_output_path": str(out / "######"), "blendfile": str(blend),
            "format": "PNG", "image_file_extension": ".png", "has_previews": False, "scene": "Scene"}
