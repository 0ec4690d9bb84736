"""Look-ahead: generate the chunks of the plans a moving viewer is about to reach, in the frames where
the plan stands still, so the frame that switches plans finds them ready. Pure Python (no bpy).

A viewer moving steadily (a camera animation, an orbit, a scrubbed timeline) re-plans every few frames,
and each re-plan needs a whole slab of new chunks at once: without look-ahead those frames cost ten to
a hundred times the others. The forecast extrapolates the viewer's last step, asks the planner which
plans it would switch to (lod.Planner.forecast), and fills a store of chunk meshes for them, nearest
first, within a time budget per frame. Generation is deterministic, so a chunk taken from the store is
the very mesh the switch frame would have made; a wrong forecast only costs the wasted work.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

from ..core.chunks import ChunkKey
from ..core.regions import RegionKey, region_of
from ..core.settings import CHUNK_CELLS, LodSettings, PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import nearest_first, transition_masks

HORIZON_STEPS = 48  # viewer steps (frames) forecast ahead
MAX_PLANS = 2  # future plans prefetched at once
MAX_STEP_CHUNKS = 4.0  # a step longer than this many level-0 chunks is a jump, not motion: no forecast
STORE_CHUNKS = 4096  # meshes the store keeps (about 15 kB each at the orbit test's sizes)
MIN_BATCH = 4  # fewer chunks than this per dispatch is not worth the dispatch
MAX_BATCH = 32  # more per dispatch overshoots a frame when the time estimate is off
MIN_LEFT_S = 0.003  # less time than this left in the frame: stop
MAX_QUOTA = 64  # chunks one frame must make at most, however close a forecast switch (it may not come)


class PrefetchStore:
    """Chunk meshes generated ahead of need, by (key, transition mask), for one planet's settings.

    An empty chunk is stored once for every mask: transition cells read only its own samples, so it
    is empty whatever its faces."""

    def __init__(self, capacity: int = STORE_CHUNKS) -> None:
        self.capacity = capacity
        self.settings: PlanetSettings | None = None
        self.meshes: dict[tuple[ChunkKey, int], ChunkMesh] = {}
        self.empty: dict[ChunkKey, ChunkMesh] = {}
        self.hits = 0  # meshes handed out, for the benchmarks

    def reset_for(self, planet: PlanetSettings) -> None:
        if planet != self.settings:
            self.meshes.clear()
            self.empty.clear()
            self.settings = planet

    def has(self, key: ChunkKey, mask: int) -> bool:
        return key in self.empty or (key, mask) in self.meshes

    def put(self, meshes: Sequence[ChunkMesh]) -> None:
        for mesh in meshes:
            if mesh.vertex_count:
                self.meshes[(mesh.key, mesh.transitions)] = mesh
            else:
                self.empty[mesh.key] = mesh
        for store in (self.meshes, self.empty):
            while len(store) > self.capacity:  # oldest first: dicts keep insertion order
                del store[next(iter(store))]

    def take(self, keys: Sequence[ChunkKey], masks: dict[ChunkKey, int]) -> tuple[list[ChunkMesh], list[ChunkKey]]:
        """(stored meshes for keys with their masks, the keys still to generate), order kept."""
        found, missing = [], []
        for key in keys:
            mesh = self.empty.pop(key, None) or self.meshes.pop((key, masks[key]), None)
            (missing if mesh is None else found).append(key if mesh is None else mesh)
        self.hits += len(found)
        return found, missing

    def keep_only(self, wanted: set[tuple[ChunkKey, int]]) -> None:
        """Forget what no forecast plan needs any more (the viewer turned, or passed them)."""
        keys = {k for k, _ in wanted}
        self.meshes = {km: m for km, m in self.meshes.items() if km in wanted}
        self.empty = {k: m for k, m in self.empty.items() if k in keys}


class Lookahead:
    """Per-planet forecast state: the viewer's last position and the plans forecast from it."""

    def __init__(self) -> None:
        self.store = PrefetchStore()
        self.last_viewer: tuple[float, float, float] | None = None
        self.last_step: tuple[float, float, float] | None = None
        self.plans: dict = {}  # cube centre -> plan, shared by successive forecasts
        self.masks: dict = {}  # id(plan) -> (plan, masks)
        self.generated = 0  # chunks generated ahead, for the benchmarks
        self.chunk_s = 1e-3  # seconds a look-ahead chunk took lately (sizes the batches)
        self.switches: list[tuple[int, frozenset[ChunkKey]]] = []  # the last forecast
        self.pieces: dict = {}  # ChunkKey -> RegionPiece of a stored mesh, made for staging
        self._memo: dict = {}  # (what, id(plan), id(shown plan)) -> result, while both stand

    def step(self, viewer: Sequence[float]) -> tuple | None:
        """Record the viewer; returns (its last step, the change of step) for the forecast, or None
        on the first call."""
        viewer = tuple(float(v) for v in viewer)
        last, self.last_viewer = self.last_viewer, viewer
        if last is None:
            return None
        step = tuple(v - w for v, w in zip(viewer, last))
        previous, self.last_step = self.last_step, step
        turn = (0.0, 0.0, 0.0) if previous is None else tuple(a - b for a, b in zip(step, previous))
        return step, turn

    def forecast(self, stream, viewer: Sequence[float], motion, planet: PlanetSettings, lod: LodSettings) -> None:
        """Forecast the next plans (self.switches) from the viewer and its motion (see step()):
        second order, so an orbiting or turning camera is followed, not left on its tangent."""
        self.store.reset_for(planet)
        self.switches = []
        if motion is None:
            return
        velocity, turn = motion
        speed = math.sqrt(sum(v * v for v in velocity))
        if not speed or speed > MAX_STEP_CHUNKS * CHUNK_CELLS * planet.voxel_size:
            return
        if math.sqrt(sum(a * a for a in turn)) > 0.25 * speed:
            turn = (0.0, 0.0, 0.0)  # a jerk, not a steady turn: extrapolate the step alone
        self._viewers = [tuple(p + k * v + 0.5 * k * (k + 1) * a for p, v, a in zip(viewer, velocity, turn))
                         for k in range(1, HORIZON_STEPS + 1)]
        if len(self.plans) > 64:
            self.plans.clear()
        self.switches = stream.planner.forecast(self._viewers, planet, lod, self.plans)[:MAX_PLANS]

    def needs(self, stream, planet: PlanetSettings, lod: LodSettings,
              plans: int = MAX_PLANS) -> tuple[list[tuple[ChunkKey, int]], int]:
        """(key, mask) the first `plans` forecast plans need that neither the screen nor the store has,
        the first plan's nearest chunks first, and the quota: how many of them this frame must make
        for each plan to be ready a frame before its switch (the last frame stages its regions).
        Drops from the store what no forecast plan needs."""
        wanted: set[tuple[ChunkKey, int]] = set()
        order: list[tuple[ChunkKey, int]] = []
        quota = 0
        for n, (index, plan) in enumerate(self.switches):
            masks = self._masks(plan, lod.transition_cells)
            viewer = self._viewers[index - 1]
            new = self._remember("new", plan, stream,
                                 lambda plan=plan, viewer=viewer: nearest_first(plan - stream.plan, viewer, planet))
            for key in new + self._changed(stream, plan, masks):
                item = (key, masks[key])
                if item not in wanted:
                    wanted.add(item)
                    if n < plans and not self.store.has(*item):
                        order.append(item)
            if n < plans:
                quota = max(quota, -(-len(order) // max(1, index - 1)))
        self.store.keep_only(wanted)
        return order, min(quota, MAX_QUOTA)

    def next_regions(self, stream) -> dict[RegionKey, tuple[ChunkMesh, ...]] | None:
        """Once every chunk of the first forecast plan is at hand: the regions that plan will change,
        each with the meshes (with triangles, in key order) it will then show. None before that."""
        if not self.switches:
            return None
        plan = self.switches[0][1]
        found = self._memo.get(("regions", id(plan), id(stream.plan), len(stream.valid)))
        if found is not None and found[0] is plan and found[1] is stream.plan:
            return found[2]  # complete once, complete until the switch
        changed = self._next_regions(stream, plan)
        if changed is not None:
            self._remember("regions", plan, stream, lambda: changed)
        return changed

    def _next_regions(self, stream, plan):
        masks = self._masks(plan, stream.transitions_of[1] if stream.transitions_of else True)
        shown: dict[RegionKey, list] = {}
        for key in sorted(plan):
            mesh = stream.chunks.get(key) if key in stream.valid else None
            if mesh is None or (mesh.vertex_count and mesh.transitions != masks[key]):
                mesh = self.store.empty.get(key) or self.store.meshes.get((key, masks[key]))
                if mesh is None:
                    return None
            if mesh.triangle_count:
                shown.setdefault(region_of(key), []).append(mesh)
        changed = {}
        for region, meshes in shown.items():
            now = [stream.chunks[k] for k in sorted(stream.by_region.get(region, ()))]
            if len(now) != len(meshes) or any(a is not b for a, b in zip(now, meshes)):
                changed[region] = tuple(meshes)
        return changed

    def _masks(self, plan: frozenset[ChunkKey], cells: bool) -> dict[ChunkKey, int]:
        entry = self.masks.get((id(plan), cells))
        if entry is None or entry[0] is not plan:
            if len(self.masks) > 8:
                self.masks.clear()
            entry = self.masks[(id(plan), cells)] = (plan, transition_masks(plan) if cells else dict.fromkeys(plan, 0))
        return entry[1]

    def _remember(self, what: str, plan, stream, make):
        """make(), computed once while `plan` and the shown plan stand (both are immutable sets)."""
        key = (what, id(plan), id(stream.plan), len(stream.valid))
        entry = self._memo.get(key)
        if entry is None or entry[0] is not plan or entry[1] is not stream.plan:
            if len(self._memo) > 16:
                self._memo.clear()
            entry = self._memo[key] = (plan, stream.plan, make())
        return entry[2]

    def _changed(self, stream, plan: frozenset[ChunkKey], masks: dict[ChunkKey, int]) -> tuple[ChunkKey, ...]:
        """Chunks shown now that the plan keeps but with other transition faces (they will be rebuilt)."""
        def make():
            chunks = stream.chunks
            return tuple(sorted(k for k in plan & stream.valid
                                if chunks[k].transitions != masks[k] and len(chunks[k].positions)))
        return self._remember("changed", plan, stream, make)

    def prefetch(self, stream, worker, planet: PlanetSettings, lod: LodSettings, deadline: float,
                 plans: int = MAX_PLANS) -> bool:
        """Generate the first `plans` forecast plans' chunks: at least the quota that keeps them on
        time (see needs()), then more until `deadline` (a perf_counter time). Returns whether all of
        them are at hand."""
        order, quota = self.needs(stream, planet, lod, plans)
        while order:
            left = deadline - time.perf_counter()
            if quota <= 0 and left < MIN_LEFT_S:
                return False
            # At least a few chunks even when the estimate says none fit: that keeps it measured.
            # A quota is made in batches of at least MAX_BATCH: small dispatches cost twice per chunk.
            wanted = max(MAX_BATCH if quota > 0 else MIN_BATCH, quota, int(left / self.chunk_s))
            batch_size = min(max(MAX_BATCH, quota), 64, len(order), wanted)
            quota -= batch_size
            batch, order = order[:batch_size], order[batch_size:]
            t0 = time.perf_counter()
            meshes = worker.generate([k for k, _ in batch], planet, transitions=[m for _, m in batch])
            # Rise fast, fall slowly: an underestimate overshoots the frame, an overestimate only waits.
            seconds = (time.perf_counter() - t0) / len(batch)
            self.chunk_s = max(seconds, 0.7 * self.chunk_s + 0.3 * seconds)
            self.store.put(meshes)
            self.generated += len(meshes)
        return True
