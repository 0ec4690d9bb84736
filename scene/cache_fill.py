"""Filling the disk cache ahead of a render: every chunk the frames' plans need (each frame's render
detail, as the render handlers plan it from the camera alone), generated once and kept, so the frames
that follow, on this machine or on a farm's other workers sharing the folder, read them instead. The
first task of the farm job type (farm/flamenco/scripts/voxel_planets_render.js)."""

from __future__ import annotations

from dataclasses import dataclass

import bpy

from ..gpu import api
from ..lod import plan as pure_plan
from ..lod import transition_masks
from . import handlers
from .planets import is_planet
from .refresh import viewer_position


@dataclass
class FillReport:
    frames: int
    chunks: int  # distinct (chunk, transition faces) the frames need, over every planet
    generated: int  # of them, made now (the rest were in the cache already)
    folder: str

    def message(self) -> str:
        return (f"Chunk cache filled for {self.frames} frames: {self.chunks:,} chunks, {self.generated:,} "
                f"generated, the rest cached already, in {self.folder}")


def parse_frames(text: str) -> list[int]:
    """Frames as Flamenco and Blender write them: "1-12", "3, 5-10", "7..9"; in order, each once."""
    frames: dict[int, None] = {}
    for part in text.replace("..", "-").split(","):
        part = part.strip()
        if not part:
            continue
        first, sep, last = part.partition("-") if not part.startswith("-") else (part, "", "")
        try:
            a, b = int(first), int(last) if sep else int(first)
        except ValueError:
            raise ValueError(f"Frames: {part!r} is not a frame or a range such as 1-12") from None
        if b < a:
            raise ValueError(f"Frames: {part!r} ends before it starts")
        frames.update((f, None) for f in range(a, b + 1))
    if not frames:
        raise ValueError(f"Frames: no frame in {text!r}")
    return list(frames)


def fill_cache(scene, frames, progress=None) -> FillReport:
    """Generate into the disk cache every chunk that rendering `frames` of `scene` needs. Raises
    ValueError (naming the setting) when the cache is off or a planet's settings are invalid, before
    anything is generated."""
    cache = api.shared_cache()
    if cache is None:
        raise ValueError("the Disk Cache is off (Preferences): there is nothing to fill")
    planets = [o for o in scene.objects if is_planet(o) and not o.planet.converted]
    settings = {o.name: o.planet.to_settings(render=True) for o in planets}  # ValueError first
    frames = list(frames)
    wanted: dict[str, dict] = {o.name: {} for o in planets}
    current = scene.frame_current
    try:
        with handlers.suspended():  # reading the cameras only: no frame builds on the way
            for frame in frames:
                scene.frame_set(frame)
                depsgraph = bpy.context.evaluated_depsgraph_get()
                for obj in planets:
                    planet, lod = settings[obj.name]
                    plan = pure_plan(viewer_position(obj, scene, depsgraph), planet, lod)
                    masks = transition_masks(plan) if lod.transition_cells else dict.fromkeys(plan, 0)
                    wanted[obj.name].update(((k, masks[k]), None) for k in plan)
    finally:
        with handlers.suspended():
            scene.frame_set(current)
    total = sum(len(items) for items in wanted.values())
    misses, done = cache.misses, 0
    worker = api.shared_worker()
    for obj in planets:
        items = sorted(wanted[obj.name])
        if not items:
            continue
        job = worker.submit([k for k, _ in items], settings[obj.name][0], transitions=[m for _, m in items])
        for meshes in job.batches():
            done += len(meshes)
            if progress:
                progress(done / max(total, 1))
    return FillReport(len(frames), total, cache.misses - misses, str(cache.folder))
