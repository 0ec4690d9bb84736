"""Synchronous refresh: plan, generate and write until the planet matches the viewer. The headless
entry point (timers never fire in background mode) and what render handlers call before a frame."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..gpu.api import shared_worker
from ..lod import plan as pure_plan
from ..lod import transition_masks
from ..schedule import heap
from ..schedule.lookahead import PrefetchStore
from ..schedule.stream import stream_for
from .scene_writer import stage_regions, write_regions
from .viewer import viewer_position

BATCH_FOR_PROGRESS = 64
LOOKAHEAD_FILL_UNTIL_S = 0.020  # the look-ahead fills no more regions this long after a refresh began
LOOKAHEAD_WAIT_UNTIL_S = 0.020  # nor waits for the last refresh's job past this (Lookahead.prefetch)
# A switch waits this long at most for the look-ahead job that completes it; then it is held a frame,
# since the switch's own writes still follow (Lookahead.hold).
LOOKAHEAD_SWITCH_WAIT_S = 0.010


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
                   lookahead: bool = False, prepared=None, render: bool = False) -> RefreshReport:
    """Bring one planet's chunks up to date for the scene camera, completely.

    deterministic: plan from the camera alone (no hysteresis, which depends on earlier frames), so two
    processes rendering the same frame build the same geometry. Raises ValueError on bad settings
    before touching anything. depsgraph: where to read the camera from (see viewer_position).
    lookahead: when the camera moved since the last refresh, generate the chunks (and fill the region
    meshes) of the plans it is heading for, each frame its share of the work up to each switch, and
    hold a switch back a few frames while that is not ready (see lookahead.py); never when
    deterministic. For frame loops (a script driving a camera along a path): it spreads a switch's
    work over the frames before it, so no frame pays for a whole switch. Off by default, since a held
    switch would leave a one-off refresh (the Refresh button after a camera move) a plan behind the
    camera.
    prepared: meshes made ahead for this refresh (a BackgroundBuild's), used before generating.
    render: with the planet's render detail (render voxel size and rings), as renders are.
    """
    t0 = time.perf_counter()
    planet, lod = planet_obj.planet.to_settings(render=render)
    stream = stream_for(planet_obj.planet.uid)
    viewer = viewer_position(planet_obj, scene, depsgraph)
    worker = shared_worker()
    plan, held = _choose_plan(stream, viewer, planet, lod, worker, t0, deterministic, lookahead)
    if stream.job_id is not None:
        worker.cancel(stream.job_id)  # a live job for an older plan
        stream.job_id = None
    shown_before = stream.plan
    todo = stream.begin(plan, planet, viewer, lod.transition_cells)
    velocity = stream.lookahead.step(viewer)
    recalled = stream.lookahead.store.recalled
    ready, todo = _take_prepared(stream, worker, planet, todo, prepared)
    recalled = stream.lookahead.store.recalled - recalled
    touched = stream.arrive(ready)
    t1 = time.perf_counter()
    touched |= _generate(stream, worker, planet, todo, progress)
    t2 = time.perf_counter()
    if touched or stream.rewrite_all or stream.objects is None:
        write_regions(planet_obj, stream, touched)  # counts the region objects (stream.objects)
    t3 = time.perf_counter()
    if lookahead and not deterministic:
        _look_ahead(planet_obj, stream, worker, viewer, velocity, planet, lod, t0,
                    switched=stream.plan is not shown_before)
    else:
        stream.lookahead.gather(worker)  # a refresh that does not look ahead leaves no job running behind it
    stream.error = None
    from .live import edit_shown

    edit_shown(planet_obj.planet.uid)
    return RefreshReport(len(todo) + len(ready), len(stream.chunks), stream.triangles,
                         stream.objects, time.perf_counter() - t0, worker.backend_name,
                         t2 - t1, t3 - t2, len(ready) - recalled, held, recalled)


def _choose_plan(stream, viewer, planet, lod, worker, t0: float, deterministic: bool, lookahead: bool):
    """(the plan to show this frame, whether the look-ahead held a switch back)."""
    if deterministic:
        return pure_plan(viewer, planet, lod), False
    if lookahead and stream.lookahead.hold(stream, viewer, planet, lod, worker, t0 + LOOKAHEAD_SWITCH_WAIT_S):
        return stream.planner.plan, True  # the switch waits (a frame or a few) for what the look-ahead prepares
    return stream.planner.update(viewer, planet, lod), False


def _take_prepared(stream, worker, planet, todo, prepared=None):
    """(meshes made ahead for the chunks to build: `prepared`, then the look-ahead's; the chunks still
    to generate)."""
    ahead = stream.lookahead
    ahead.store.reset_for(planet)
    ready = []
    if prepared:
        made = PrefetchStore(capacity=len(prepared))
        made.put(prepared)
        ready, todo = made.take(todo, stream.transitions)
    more, todo = ahead.store.take(todo, stream.transitions)
    ready += more
    if todo and ahead.making(todo, stream.transitions):
        ahead.gather(worker)  # the last look-ahead job holds some of them
        more, todo = ahead.store.take(todo, stream.transitions)
        ready += more
    return ready, todo


def _generate(stream, worker, planet, todo, progress) -> set:
    """Generate the chunks left to build, in batches that report progress; returns the touched regions."""
    t1 = time.perf_counter()
    touched = set()
    for start in range(0, len(todo), BATCH_FOR_PROGRESS):
        batch = todo[start : start + BATCH_FOR_PROGRESS]
        touched |= stream.arrive(worker.generate(batch, planet, transitions=stream.transitions_for(batch)))
        if progress:
            progress(min(start + BATCH_FOR_PROGRESS, len(todo)) / max(len(todo), 1))
    touched |= stream.drop_ready()
    if todo:
        heap.after_build(time.perf_counter() - t1)  # a long one: the cycle collector's full pass now
    return touched


def _look_ahead(planet_obj, stream, worker, viewer, velocity, planet, lod, t0: float, switched: bool) -> None:
    """This frame's share of the work for the plans the camera is heading for.

    The region fills go first, from the chunks at hand, while the generator still makes the last
    refresh's job, so frames whose jobs run long still fill regions; then this frame's job, which runs
    on into the next refresh. A frame that switched plans has paid for the switch and fills nothing."""
    ahead = stream.lookahead
    ahead.since_switch = 0 if switched else ahead.since_switch + 1
    ahead.forecast(stream, viewer, velocity, planet, lod, since_switch=ahead.since_switch)
    if not switched:
        stage_regions(planet_obj, stream, t0 + LOOKAHEAD_FILL_UNTIL_S)
    ahead.prefetch(stream, worker, planet, t0 + LOOKAHEAD_WAIT_UNTIL_S)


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
        self.job_id = self.worker.submit(self.keys, planet, transitions=[masks[k] for k in self.keys],
                                         collect=True) if self.keys else None

    @property
    def fraction(self) -> float:
        if self.job_id is None:
            return 1.0
        return self.worker.chunks_done(self.job_id) / len(self.keys)

    def finished(self) -> bool:
        return self.job_id is None or self.worker.finished(self.job_id)

    def meshes(self) -> list:
        """All the meshes, once finished (collected from the generator once, then kept)."""
        if self._meshes is None:
            self._meshes = [] if self.job_id is None else self.worker.collect(self.job_id)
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
        if self.job_id is not None and self._meshes is None:
            self.worker.discard(self.job_id)
        self.job_id = None


def _rebuild(mesh, mask: int) -> bool:
    """Whether a shown chunk must be made again for the plan's transition faces (an empty one never)."""
    return bool(mesh.vertex_count) and mesh.transitions != mask
