"""Look-ahead: generate the chunks of the plans a moving viewer is about to reach, in the frames where
the plan stands still, so the frame that switches plans finds them ready. Pure Python (no bpy).

A viewer moving steadily (a camera animation, an orbit, a scrubbed timeline) re-plans every few frames,
and each re-plan needs a whole slab of new chunks at once: without look-ahead those frames cost ten to
a hundred times the others. The forecast extrapolates the viewer's last steps, asks the planner which
plans it would switch to (lod.Planner.forecast), and fills a store of chunk meshes for the next two,
nearest first: each frame its share of the work up to each switch, spread evenly over the frames
before it, as one job that runs on into the next frame's planning (prefetch, gather).
scene_writer.stage_regions fills the region meshes those plans change the same way, so a
switch frame only swaps meshes in; a switch whose work is not ready may be held back a few frames
(hold). Generation is deterministic, so a chunk taken from the store is the very mesh the switch frame
would have made; a wrong forecast only costs the wasted work.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import islice

from ..core.chunks import ChunkKey
from ..core.regions import RegionKey, region_of, region_pieces
from ..core.settings import CHUNK_CELLS, LodSettings, PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import nearest_first, snap_centre, snap_step, transition_masks

HORIZON_STEPS = 48  # viewer steps (frames) forecast ahead
MAX_PLANS = 2  # future plans prefetched at once
MAX_STEP_CHUNKS = 4.0  # a step longer than this many level-0 chunks is a jump, not motion: no forecast
STORE_CHUNKS = 4096  # meshes the store keeps (about 15 kB each at the orbit test's sizes)
MAX_QUOTA = 40  # chunks one frame must make at most, however close a forecast switch (it may not come;
# a switch that is not ready waits a few frames instead, see hold)
MAX_STAGED = 6  # regions one frame fills at most, for the same reason
MAX_JOBS = 2  # prefetch jobs in flight at most: one running, one queued behind it for when it ends
# A switch may wait for its chunks and regions while the viewer is less than this many level-0 chunks
# past the planner's margin, for at most MAX_HOLD_FRAMES frames: work the per-frame caps left over then
# lands in later frames, not in one. The viewer stays rings - 5.25 chunks inside level 0 at the
# defaults (2.75 at 8 rings). In the orbit test (voxel 128, 3.6 frames a chunk) 1 chunk of grace left
# a third of the switches with region meshes to fill; 2 left the first switch after the camera starts
# (343 chunks and 38 regions, made from nothing in 16 frames) 13-18 regions short in half the runs
# (41-71 ms), 3 none (EPYC, four alternated runs each, the same average).
GRACE_CHUNKS = 3.0
MAX_HOLD_FRAMES = 12
# Two switches this close (crossings of two axes' margins, where a camera moves diagonally to the
# grid) become one, where the grace allows holding the first until the second: the look-ahead prepares
# the later plan alone. Holding the first for its own work could otherwise run into the second's
# crossing, and the planner would then jump to a plan nothing was staged for (measured: 37-49 region
# fills, 108-180 ms, in one frame). Not as far as MAX_HOLD_FRAMES: merged switches are the biggest
# (up to 600 chunks), and merging within 12 frames made more of them.
MERGE_FRAMES = 8


class PrefetchStore:
    """Chunk meshes generated ahead of need, by (key, transition mask), for one planet's settings.

    An empty chunk is stored once for every mask: transition cells read only its own samples, so it
    is empty whatever its faces."""

    def __init__(self, capacity: int = STORE_CHUNKS) -> None:
        self.capacity = capacity
        self.settings: PlanetSettings | None = None
        self.meshes: dict[tuple[ChunkKey, int], ChunkMesh] = {}
        self.empty: dict[ChunkKey, ChunkMesh] = {}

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
        self.masks: dict = {}  # id(plan) -> (plan, masks)
        self.switches: list[tuple[int, frozenset[ChunkKey]]] = []  # the last forecast
        self.pieces: dict = {}  # ChunkKey -> RegionPiece of a stored mesh (made with its job, or for staging)
        self._memo: dict = {}  # (what, id(plan), id(shown plan)) -> result, while both stand
        self._orders: list[list[tuple[ChunkKey, int]]] = []  # per forecast plan: what it still needs
        self.since_switch = 1  # frames since the shown plan last switched (refresh keeps count); the first
        # forecast, like the frame after a switch, makes only the next plan's lists
        self.held = 0  # frames the current switch has been held back (hold)
        self.merged: tuple = ()  # the plans merged into the next forecast one (_merge_close)
        self.merges = 0  # switches merged into the next, for tests and benchmarks
        self.holds = 0  # frames held in all, for tests and benchmarks
        self.unstaged = 0  # regions the next switch still needs filled (stage_regions)
        self._lists: dict = {}  # id(plan) -> (plan, all (key, mask) it needs, state made for): plan_frame
        self._blocked: dict = {}  # plan number -> region -> the first (key, mask) it waits for (next_regions)
        self._blocked_for: dict = {}  # plan number -> the state those were found in
        self._by_region_of: dict = {}  # id(plan) -> (plan, its keys by region)
        self._quota = 0  # chunks this frame must still make (plan_frame)
        # The prefetch jobs in flight, oldest first (at most MAX_JOBS), and all their (key, mask) items.
        # They run on while the frame ends and the next one plans (see prefetch).
        self._jobs: list[_Job] = []
        self._flying: frozenset = frozenset()
        self._flying_next = False  # whether they make any chunk the next forecast plan needs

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

    def forecast(self, stream, viewer: Sequence[float], motion, planet: PlanetSettings, lod: LodSettings,
                 since_switch: int = 2) -> None:
        """Forecast the next plans (self.switches) from the viewer and its motion (see step()):
        second order, so an orbiting or turning camera is followed, not left on its tangent. Then
        plan this frame's work (plan_frame).

        since_switch: frames since the plan last switched. The switch frame is the costliest: it
        forecasts only the next plan and works from its lists as made before the switch. The frame after
        remakes those lists (the shown chunks changed) and stages; the plan after next waits one more.
        """
        self.store.reset_for(planet)
        self.switches, self._orders, self._quota = [], [], 0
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
        limit = 1 if since_switch < 2 else MAX_PLANS
        switches = stream.planner.forecast(self._viewers, planet, lod, limit=limit + 1)
        merged = self._merge_close(switches, stream.planner.centre, planet, lod)
        self.merges += sum(1 for p in merged if not _holds(self.merged, p))
        self.merged = merged
        self.switches = switches[:limit]
        self.plan_frame(stream, planet, lod, settle=since_switch == 0, whole=limit == MAX_PLANS)

    def _merge_close(self, switches: list, centre, planet: PlanetSettings, lod: LodSettings):
        """Merge each forecast switch into the next where that comes within MERGE_FRAMES and the
        viewer will then still be within GRACE_CHUNKS of the margin around the centre before the
        first of them (so hold can keep the plan through them); in place.
        Returns the plans merged away from the next switch (all of them: a chain of three close
        switches holds through the first two), or ().

        Keeping only the last of a chain lost the first: the planner then switched to it, a plan the
        look-ahead had prepared nothing for (the orbit test at 4 rings and voxel 128, where switches
        come every 7 frames: 19 such switches an orbit, 28-112 ms each)."""
        edge = CHUNK_CELLS * planet.voxel_size
        limit = hold_limit(lod)
        merged_first: list = []
        k = 0
        while k + 1 < len(switches):
            (index, plan), (later, _) = switches[k], switches[k + 1]
            viewer = self._viewers[later - 1]
            if later - index <= MERGE_FRAMES and all(abs(v / edge - c) < limit for v, c in zip(viewer, centre)):
                if k == 0:
                    merged_first.append(plan)
                del switches[k]  # the later plan, reached from the same centre
                continue
            centre = snap_centre(self._viewers[index - 1], planet, lod.rings)  # the plan switched to
            k += 1
        return tuple(merged_first)

    def plan_frame(self, stream, planet: PlanetSettings, lod: LodSettings, settle: bool = False,
                   whole: bool = True) -> None:
        """This frame's work lists: for each forecast plan, the (key, mask) it needs that neither the
        screen nor the store has (the first plan's first; region by region, the nearest region first),
        and the quota: how many of them this frame must make for each plan to be ready by its switch,
        spread evenly over the frames left. Drops from the store what no forecast plan needs (only
        when `whole`: forecast as far as it goes). Each plan's list is made once while the shown
        chunks stand (see forecast for settle)."""
        state = (id(stream.plan), stream.changes, lod.transition_cells)
        lists, remade = [], False
        for index, plan in self.switches:
            entry = self._lists.get(id(plan))
            if entry is None or entry[0] is not plan or (entry[2] != state and not settle):
                if settle:
                    lists.append(())  # a plan new to the forecast: from the next frame on
                    continue
                masks = self.masks_for(plan, lod.transition_cells)
                keys = nearest_first(plan - stream.plan, self._viewers[index - 1], planet)
                keys = region_by_region(keys + self._changed(stream, plan, masks))
                entry = self._lists[id(plan)] = (plan, [(k, masks[k]) for k in keys], state)
                remade = True
            lists.append(entry[1])
        if remade and whole:
            self._lists = {id(p): self._lists[id(p)] for _, p in self.switches if id(p) in self._lists}
            self.store.keep_only({item for items in lists for item in items})
        seen: set = set()
        empty, stored, valid, chunks = self.store.empty, self.store.meshes, stream.valid, stream.chunks
        flying = self._flying
        self._orders = []
        for items in lists:
            order = []
            for item in items:
                if item in seen or item[0] in empty or item in stored or item in flying:
                    continue
                seen.add(item)
                if settle and item[0] in valid:  # a list made before the switch: shown since?
                    mesh = chunks[item[0]]
                    if mesh.transitions == item[1] or not mesh.vertex_count:
                        continue
                order.append(item)
            self._orders.append(order)
        quota = cumulative = 0
        for (index, _), order in zip(self.switches, self._orders):
            cumulative += len(order)
            quota = max(quota, -(-cumulative // self.frames_to(index)))
        self._quota = min(quota, MAX_QUOTA)

    def frames_to(self, index: int) -> int:
        """Frames, this one included, to have a forecast switch ready in: up to the switch (index: the
        viewer step that makes it). The grace a switch may be held for (see hold) is kept for bursts
        the forecast did not see coming."""
        return max(1, index)

    def hold(self, stream, viewer: Sequence[float], planet: PlanetSettings, lod: LodSettings, worker,
             until: float | None = None) -> bool:
        """Whether this frame keeps the plan shown although the planner would switch: only while the
        plan it would switch to is the one the look-ahead prepares and is not ready (with the last
        frame's job taken in where it makes chunks of that plan), the viewer is less than
        GRACE_CHUNKS past the planner's margin, the next frame's viewer (extrapolated) would not jump
        past that plan, and for at most MAX_HOLD_FRAMES frames; or while the plan it would switch to
        was merged into the next forecast one (_merge_close), within the same grace. The viewer stays
        deep inside the level-0 cube, and the switch frame then only swaps meshes in. The wait for a
        job that completes the switch ends at `until` (a perf_counter time): the switch is then held."""
        planner = stream.planner
        held, self.held = self.held, 0
        if not self.switches or held >= MAX_HOLD_FRAMES:
            return False
        now = planner.forecast([viewer], planet, lod, limit=1)
        if not now or now[0][1] == planner.plan:
            return False  # no switch, or one that changes nothing shown (no chunks either side)
        edge = CHUNK_CELLS * planet.voxel_size
        if _holds(self.merged, now[0][1]):
            pass  # a switch merged into the next one: keep the plan until that comes
        elif now[0][1] is self.switches[0][1]:
            if self._flying_next and self._job_completes_next():
                self.gather(worker, until)  # they hold the last chunks the switch waits for; else they run on
            if self.ready(stream):
                return False
            if self.last_viewer is not None:
                ahead = [2 * float(v) - w for v, w in zip(viewer, self.last_viewer)]
                if snap_centre(ahead, planet, lod.rings) != snap_centre(viewer, planet, lod.rings):
                    return False  # held on, the next frame would jump past this plan to one not staged
        else:
            return False
        limit = hold_limit(lod)
        if any(abs(float(v) / edge - c) >= limit for v, c in zip(viewer, planner.centre)):
            return False
        self.held, self.holds = held + 1, self.holds + 1
        return True

    def _job_completes_next(self) -> bool:
        """Whether the jobs in flight make every chunk the next plan still lacks: only then can
        waiting for them now let the switch through this frame."""
        has, flying = self.store.has, self._flying
        return all(item in flying for item in (self._orders[0] if self._orders else ()) if not has(*item))

    def ready(self, stream) -> bool:
        """Whether the next forecast plan has every chunk at hand and every region it changes filled
        (as of this frame's work; chunks still in a prefetch job are not at hand, but jobs making
        only later plans' chunks does not keep the switch waiting)."""
        empty, stored = self.store.empty, self.store.meshes
        chunks_in = all(item[0] in empty or item in stored for item in (self._orders[0] if self._orders else ()))
        return chunks_in and not self.unstaged and not self._flying_next

    def next_regions(self, stream, n: int = 0, skip=()) -> tuple[dict[RegionKey, tuple[ChunkMesh, ...]], int]:
        """For the n-th forecast plan (0: the next, 1: the one after): the regions its switch will
        change whose chunks are all at hand, each with the meshes (with triangles, in key order) it will
        then show; and how many more it will change once their chunks are in. The plan after next is
        compared with the next one (so a region can be filled for both, before either switch). Regions
        in `skip` are left out of both. ({}, 0) without such a forecast."""
        if len(self.switches) <= n:
            return {}, 0
        cells = stream.transitions_of[1] if stream.transitions_of else True
        plan = self.switches[n][1]
        masks = self.masks_for(plan, cells)
        before = self.switches[0][1] if n else None  # the state it switches from: shown, or plan 0's
        if n:
            masks_before = self.masks_for(before, cells)
            regions = self._remember(("regions", id(before)), plan, stream,
                                     lambda: _changed_between(before, masks_before, plan, masks))
        else:
            regions = self._remember("regions", plan, stream, lambda: self._changing_regions(stream, plan, masks))
        state = (id(plan), id(before), id(stream.plan), stream.changes)
        blocked = self._blocked.setdefault(n, {})
        if self._blocked_for.get(n) != state:
            blocked.clear()
            self._blocked_for[n] = state
        empty, stored = self.store.empty, self.store.meshes
        ready, waiting = {}, 0
        for region in regions:
            if region in skip:
                continue
            item = blocked.get(region)
            if item is not None and item[0] not in empty and item not in stored:
                waiting += 1  # still waiting for the chunk it waited for last time
                continue
            meshes = self._region_meshes(stream, region, plan, masks, before, masks_before if n else None, blocked)
            if meshes is None:
                waiting += 1
                continue
            if not meshes:
                continue  # nothing left to show there: the switch removes the region's object
            if n:
                now = self._region_meshes(stream, region, before, masks_before, None, None, blocked)
                if now is None:
                    waiting += 1
                    continue
            else:
                now = [stream.chunks[k] for k in sorted(stream.by_region.get(region, ()))]
            if len(now) != len(meshes) or any(a is not b for a, b in zip(now, meshes)):
                ready[region] = tuple(meshes)
        return ready, waiting

    def _region_meshes(self, stream, region, plan, masks, before, masks_before, blocked) -> list[ChunkMesh] | None:
        """The meshes with triangles a region shows once `plan` is shown (after `before`, when given:
        the next plan, whose meshes it keeps where the faces agree), or None, noting in `blocked` the
        first chunk it waits for."""
        if self._by_region_of.get(id(plan), (None,))[0] is not plan:  # depends on the plan alone
            if len(self._by_region_of) > 4:
                self._by_region_of.clear()
            self._by_region_of[id(plan)] = (plan, _by_region(plan))
        empty, stored, chunks, valid = self.store.empty, self.store.meshes, stream.chunks, stream.valid
        meshes = []
        for key in self._by_region_of[id(plan)][1].get(region, ()):
            mask, mesh = masks[key], None
            if before is not None and key in before:  # shown after the next switch: that mesh, if alike
                mesh = self._region_mesh(stream, key, masks_before[key])
                if mesh is not None and mesh.vertex_count and mesh.transitions != mask:
                    mesh = None
            elif before is None and key in valid:
                mesh = chunks[key]
                if mesh.vertex_count and mesh.transitions != mask:
                    mesh = None
            if mesh is None:
                mesh = empty.get(key) or stored.get((key, mask))
                if mesh is None:
                    blocked[region] = (key, mask)
                    return None
            if mesh.triangle_count:
                meshes.append(mesh)
        return meshes

    def _region_mesh(self, stream, key, mask) -> ChunkMesh | None:
        """The mesh a chunk of the next plan will show with `mask`: shown now if alike, else stored."""
        if key in stream.valid:
            mesh = stream.chunks[key]
            if not mesh.vertex_count or mesh.transitions == mask:
                return mesh
        return self.store.empty.get(key) or self.store.meshes.get((key, mask))

    def _changing_regions(self, stream, plan, masks) -> list[RegionKey]:
        """Regions whose content the switch to `plan` may change: those of chunks it adds, drops or
        rebuilds with other transition faces, or of leftovers still shown; in order."""
        keys = (plan - stream.plan) | (stream.plan - plan) | set(self._changed(stream, plan, masks))
        keys |= set(stream.chunks) - stream.valid
        return sorted({region_of(k) for k in keys})

    def masks_for(self, plan: frozenset[ChunkKey], cells: bool) -> dict[ChunkKey, int]:
        """The plan's transition masks (all 0 without transition cells), computed once per plan object:
        the stream asks again for the plan a forecast already needed. Read-only."""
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

    def prefetch(self, stream, worker, planet: PlanetSettings, deadline: float | None = None) -> None:
        """Submit this frame's quota of the forecast plans' chunks (plan_frame's lists, the next plan's
        first) as one job, after taking in the jobs of earlier frames that are done (gather). A job
        runs on while the frame ends and the next one plans, forecasts and fills regions; a switch that
        needs its chunks waits for it. This waits until `deadline` (a perf_counter time) at most: a job
        not finished then runs on, and this frame's job queues behind it, so the generator never idles
        between jobs (a switch frame, or the first frames of a camera that starts moving, where every
        job is big); with MAX_JOBS in flight it submits nothing. Only the quota: making more sooner,
        in frames that had time, cost more on llvmpipe than it saved (small batches, and chunks for
        plans that did not come)."""
        if not self.gather(worker, deadline) and len(self._jobs) >= MAX_JOBS:
            return  # the generator is behind: nothing more until it catches up
        batch = [item for order in self._orders for item in order
                 if not self.store.has(*item) and item not in self._flying]
        batch = batch[: max(0, self._quota)]
        self._quota -= len(batch)
        if batch:
            job = worker.submit([k for k, _ in batch], planet, transitions=[m for _, m in batch], collect=True,
                                prepare=_pieces_with_triangles)
            self._jobs.append(_Job(worker, job, planet, frozenset(batch)))
            self._note_flying()

    def abandon(self) -> None:
        """Drop the prefetch jobs in flight unseen (the planet's stream is going away)."""
        for job in self._jobs:
            job.worker.discard(job.job_id)
        self._jobs = []
        self._note_flying()

    def making(self, keys, masks: dict[ChunkKey, int]) -> bool:
        """Whether a prefetch job in flight makes any of these keys (with these masks)."""
        flying = self._flying
        return bool(flying) and any((k, masks[k]) in flying for k in keys)

    def gather(self, worker, until: float | None = None) -> bool:
        """Wait for the prefetch jobs in flight, oldest first, and keep their meshes in the store
        (unless the planet's settings changed meanwhile). With `until` (a perf_counter time), wait no
        longer than that: returns False when a job is still running then (it runs on), else True."""
        while self._jobs:
            job = self._jobs[0]
            if until is not None and job.worker is worker and not worker.wait(job.job_id, until):
                return False
            del self._jobs[0]
            if job.worker is worker:  # else the generator was restarted, and the job is gone with it
                meshes, pieces = worker.collect_prepared(job.job_id)
                if job.planet == self.store.settings:
                    self.store.put(meshes)
                    self.keep_pieces(pieces)
            self._note_flying()
        return True

    def keep_pieces(self, pieces) -> None:
        """Keep region pieces of stored meshes (by their mesh's key), bounded as the store is: oldest
        first, whether or not staging ever asks for them."""
        self.pieces.update((piece.source.key, piece) for piece in pieces)
        for key in list(islice(self.pieces, max(0, len(self.pieces) - self.store.capacity))):
            del self.pieces[key]

    def _note_flying(self) -> None:
        """_flying and _flying_next, from the jobs in flight."""
        self._flying = frozenset().union(*(job.items for job in self._jobs))
        self._flying_next = bool(self._orders) and not self._flying.isdisjoint(self._orders[0])


@dataclass(frozen=True)
class _Job:
    """A prefetch job in flight: where it was submitted, for which settings, and its (key, mask) items."""

    worker: object
    job_id: int
    planet: PlanetSettings
    items: frozenset


def _pieces_with_triangles(meshes, planet: PlanetSettings) -> list:
    """The region pieces of the meshes with triangles, made on the generator thread while the main
    thread works (scene_writer takes them from Lookahead.pieces, the stream from there)."""
    return region_pieces([m for m in meshes if m.triangle_count], planet)


def _holds(plans, plan) -> bool:
    """Whether `plan` is one of `plans`, by identity (plans are big sets: equality would compare them)."""
    return any(p is plan for p in plans)


def hold_limit(lod: LodSettings) -> float:
    """How far (level-0 chunks, per axis) from the level-0 cube's centre the viewer may go while a
    switch is held: GRACE_CHUNKS past the planner's margin, but not out of the level-0 cube (at 1-4
    rings the grace would take it there; the planner's own margin may, at 1 ring)."""
    margin = snap_step(lod.rings) / 2 + lod.hysteresis
    return max(margin, min(margin + GRACE_CHUNKS, float(lod.rings)))


def region_by_region(keys: Sequence[ChunkKey]) -> list[ChunkKey]:
    """The keys grouped by region, regions in the order of their first key, keys in order within each.

    Made in this order, the chunks complete one region after another, and stage_regions fills each
    region as soon as it is complete, a few every frame. Made nearest first across regions, nearly every
    region waited for its last chunk until the last frames before the switch, and the big switches
    (70-80 regions) found a third of them unfilled."""
    groups: dict[RegionKey, list[ChunkKey]] = {}
    for key in keys:
        groups.setdefault(region_of(key), []).append(key)
    return [key for group in groups.values() for key in group]


def _changed_between(before, masks_before, plan, masks) -> list[RegionKey]:
    """Regions whose content may differ between two plans: of chunks only one has, or both with other
    transition faces; in order."""
    keys = set(plan - before) | (before - plan)
    keys.update(k for k in plan & before if masks[k] != masks_before[k])
    return sorted({region_of(k) for k in keys})


def _by_region(plan) -> dict[RegionKey, list[ChunkKey]]:
    """A plan's keys by region, each list in key order."""
    out: dict[RegionKey, list[ChunkKey]] = {}
    for key in sorted(plan):
        out.setdefault(region_of(key), []).append(key)
    return out
