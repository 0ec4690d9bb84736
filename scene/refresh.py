"""Synchronous refresh, a straight pipeline: settings and the viewer (the scene camera, in planet
space) -> plan -> what the stream already has -> generate the rest -> write the regions, until the
planet matches the viewer. The headless entry point
(timers never fire in background mode) and what render handlers call before a frame. The frame loop
(frame_loop.py) and live mode (live.py) wrap the same steps with the look-ahead."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..gpu.api import shared_worker
from ..lod import plan as pure_plan
from ..lod import transition_masks
from ..schedule import heap
from ..schedule.stream import stream_for
from .scene_writer import write_regions

BATCH_FOR_PROGRESS = 64


@dataclass
class RefreshReport:
    built: int
    chunks: int
    triangles: int
    objects: int
    seconds: float
    backend: str
    generate_s: float = 0.0  # waiting for the generator
    write_s: float = 0.0  # writing region meshes
    prefetched: int = 0  # of `built`, how many an earlier refresh's look-ahead had made
    held: bool = False  # the look-ahead kept the plan one more frame (its switch was not ready)
    recalled: int = 0  # of `built`, how many the switch took straight from the meshes shown before

    def message(self) -> str:
        if not self.triangles:
            return (f"No surface to show: the {self.chunks} chunks around the camera are all inside or "
                    "outside the planet (move the camera near the surface, or raise 'Max Levels')")
        return (f"{self.chunks} chunks ({self.built} built), {self.triangles:,} triangles in "
                f"{self.objects} objects, {self.seconds:.2f} s on {self.backend}")


def refresh_planet(planet_obj, scene, progress=None, deterministic: bool = False, depsgraph=None,
                   prepared=None, render: bool = False) -> RefreshReport:
    """Bring one planet's chunks up to date for the scene camera, completely: settings, plan, what the
    stream has, generate the rest, write the regions.

    deterministic: plan from the camera alone (no hysteresis, which depends on earlier frames), so two
    processes rendering the same frame build the same geometry. Raises ValueError on bad settings
    before touching anything. depsgraph: where to read the camera from (see viewer_position).
    prepared: meshes made ahead for this refresh (a BackgroundBuild's), used before generating.
    render: with the planet's render detail (render voxel size and rings), as renders are.
    A frame loop that looks ahead wraps the same steps (frame_loop.refresh_frame).
    """
    t0 = time.perf_counter()
    planet, lod = planet_obj.planet.to_settings(render=render)
    stream = stream_for(planet_obj.planet.uid)
    viewer = viewer_position(planet_obj, scene, depsgraph)
    plan = pure_plan(viewer, planet, lod) if deterministic else stream.planner.update(viewer, planet, lod)
    report, _ = show_plan(planet_obj, stream, plan, planet, lod, viewer, t0, progress, prepared)
    stream.store.gather(shared_worker())  # a refresh leaves no look-ahead job running behind it
    report.seconds = time.perf_counter() - t0
    return report


def viewer_position(planet_obj, scene, depsgraph=None) -> tuple[float, float, float]:
    """The scene camera in planet space; with no camera, a point three radii above the north pole, so
    the coarse levels show the whole planet.

    depsgraph: read the camera and planet as that depsgraph evaluated them. During an animation
    render only the render depsgraph has them at the frame being rendered; the original objects
    still hold the viewport's frame.
    """
    camera = scene.camera
    if camera is None:
        return (0.0, 0.0, 3.0 * float(planet_obj.planet.radius))
    if depsgraph is not None:
        camera = camera.evaluated_get(depsgraph)
        planet_obj = planet_obj.evaluated_get(depsgraph)
    return to_planet(planet_obj, camera.matrix_world.translation)


def to_planet(planet_obj, world_point) -> tuple[float, float, float]:
    """A world-space point in the planet's own space (the planet Empty's local frame)."""
    local = planet_obj.matrix_world.inverted() @ world_point
    return (float(local.x), float(local.y), float(local.z))


def show_plan(planet_obj, stream, plan, planet, lod, viewer, t0: float, progress=None, prepared=None):
    """Show `plan` for `planet`: the chunks the stream has (shown, made ahead, shown before, or
    `prepared`), the rest generated, the regions they change written. Returns (the report, the
    viewer's motion since the last refresh)."""
    worker = shared_worker()
    if stream.job is not None:
        stream.job.cancel()  # a live job for an older plan
        stream.job = None
    todo = stream.begin(plan, planet, viewer, lod.transition_cells)
    motion = stream.motion.step(viewer)
    recalled = stream.store.recalled
    ready, todo = stream.take_made(todo, worker, prepared)
    recalled = stream.store.recalled - recalled
    touched = stream.arrive(ready)
    t1 = time.perf_counter()
    touched |= _generate(stream, worker, planet, todo, progress)
    t2 = time.perf_counter()
    if touched or stream.rewrite_all or stream.objects is None:
        write_regions(planet_obj, stream, touched)  # counts the region objects (stream.objects)
    t3 = time.perf_counter()
    stream.error = None
    stream.edited_at = None  # what an edit changed is shown: no auto refresh is due
    report = RefreshReport(len(todo) + len(ready), len(stream.chunks), stream.triangles, stream.objects,
                           t3 - t0, worker.backend_name, t2 - t1, t3 - t2, len(ready) - recalled, False, recalled)
    return report, motion


def _generate(stream, worker, planet, todo, progress) -> set:
    """Generate the chunks left to build, in batches that report progress; returns the touched regions."""
    t1 = time.perf_counter()
    touched = set()
    for start in range(0, len(todo), BATCH_FOR_PROGRESS):
        batch = todo[start : start + BATCH_FOR_PROGRESS]
        touched |= stream.arrive(worker.generate(batch, planet, transitions=stream.transitions_for(batch)))
        if progress:
            progress(min(start + BATCH_FOR_PROGRESS, len(todo)) / max(len(todo), 1))
    touched |= stream.drop_leftovers()  # the whole plan is in: no leftover is needed any more
    if todo:
        heap.after_build(time.perf_counter() - t1)  # a long one: the cycle collector's full pass now
    return touched


class BackgroundBuild:
    """The generation of a refresh, run on the generator thread while Blender stays responsive: the
    chunks the planet's next refresh needs, made ahead and handed to refresh_planet(prepared=...).
    Nothing in the scene or the planet's stream changes until then, so cancelling leaves the planet
    exactly as it was shown."""

    def __init__(self, planet_obj, scene):
        planet, lod = planet_obj.planet.to_settings()  # ValueError before anything starts
        self.planet = planet
        stream = stream_for(planet_obj.planet.uid)
        plan = stream.planner.update(viewer_position(planet_obj, scene), planet, lod)
        masks = transition_masks(plan) if lod.transition_cells else dict.fromkeys(plan, 0)
        shown = stream.reusable(planet)  # after a stamp, all but the chunks it reaches
        self.keys = sorted(k for k in plan if k not in shown or _rebuild(shown[k], masks[k]))
        self.worker = shared_worker()
        self._meshes = None
        self.job = self.worker.submit(self.keys, planet,
                                      transitions=[masks[k] for k in self.keys]) if self.keys else None

    @property
    def fraction(self) -> float:
        if self.job is None:
            return 1.0
        return self.job.chunks_done() / len(self.keys)

    def finished(self) -> bool:
        return self.job is None or self.job.finished()

    def meshes(self) -> list:
        """All the meshes, once finished (collected from the generator once, then kept)."""
        if self._meshes is None:
            self._meshes = [] if self.job is None else self.job.collect()
        return self._meshes

    def meshes_for(self, planet_obj) -> list:
        """The meshes, if the planet's settings are still those they were made for (else none: an
        edit during the build makes them stale, and the refresh generates what it needs itself)."""
        meshes = self.meshes()
        try:
            current, _ = planet_obj.planet.to_settings()
        except ValueError:
            return []
        return meshes if current == self.planet else []

    def cancel(self) -> None:
        if self.job is not None and self._meshes is None:
            self.job.cancel()
        self.job = None


def _rebuild(mesh, mask: int) -> bool:
    """Whether a shown chunk must be made again for the plan's transition faces (an empty one never)."""
    return bool(mesh.vertex_count) and mesh.transitions != mask
