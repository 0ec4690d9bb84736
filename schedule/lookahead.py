"""Look-ahead: generate the chunks of the plans a moving viewer is about to reach, in the frames where
the plan stands still, so the frame that switches plans finds them ready. Pure Python (no bpy).

A viewer moving steadily (a camera animation, an orbit, a scrubbed timeline) re-plans every few frames,
and each re-plan needs a whole slab of new chunks at once: without look-ahead those frames cost many
times the others. The forecast extrapolates the viewer's last steps (extrapolate), asks the planner
which plans it would switch to (lod.Planner.forecast), merges switches that come close together
(merge_close_switches), and fills a store of chunk meshes for the next two, nearest first: each frame
its share of the work up to each switch (work_lists, frame_quota), as one job that runs on into the next
frame's planning (Lookahead.prefetch, MeshStore.gather). scene_writer.stage_regions fills the region
meshes those plans change the same way (Lookahead.next_regions), so a switch frame only swaps meshes
in; a switch whose work is not ready may be held back a few frames (hold_decision). Generation is
deterministic, so a chunk taken from the store is the very mesh the switch frame would have made; a
wrong forecast only costs the wasted work.

The module-level functions are the decisions, with explicit inputs and outputs; Lookahead keeps what
lasts from frame to frame (this frame's forecast and work lists, holds, counters) and memoises what is
derived from plans (PlanCache). What it fills belongs to the planet's stream: the mesh store and its
jobs in flight (store.py), the viewer's motion (motion.py), the plans' transition masks; a refresh
takes from them without looking ahead.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

from ..core.chunks import ChunkKey
from ..core.regions import RegionKey, group_by_region, pieces_with_triangles
from ..core.settings import LodSettings, PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import chunk_edge, replan_margin, snap_centre
from .motion import Viewer, ViewerMotion
from .store import Item, MeshStore, PlanCache, plan_masks
from .work_lists import (
    Switch,
    changing_regions,
    frame_quota,
    frames_to,
    plan_items,
    rebuilt,
    region_meshes,
    regions_between,
    work_lists,
)

HORIZON_STEPS = 48  # viewer steps (frames) forecast ahead
MAX_PLANS = 2  # future plans prefetched at once
MAX_STEP_CHUNKS = 4.0  # a step longer than this many level-0 chunks is a jump, not motion: no forecast
MAX_STAGED = 6  # regions one frame fills at most, for the same reason
MAX_JOBS = 2  # prefetch jobs in flight at most: one running, one queued behind it for when it ends
# A switch may wait for its chunks and regions while the viewer is less than GRACE_CHUNKS level-0
# chunks past the planner's margin, for at most MAX_HOLD_FRAMES frames, so that the work the per-frame
# caps left over lands in later frames rather than in one. With less grace the first switch after a
# camera starts, made from nothing in a few frames, still has regions to fill when it comes. At 8
# rings (the default) the viewer stays 2.75 chunks inside the level-0 cube (see hold_limit).
GRACE_CHUNKS = 3.0
MAX_HOLD_FRAMES = 12
# Two switches this close (crossings of two axes' margins, where a camera moves diagonally to the
# grid) become one where the grace allows holding the first until the second: the look-ahead prepares
# the later plan alone. Holding the first for its own work could otherwise run into the second's
# crossing, and the planner would then jump to a plan nothing was staged for. The reach is shorter
# than MAX_HOLD_FRAMES because merged switches are the biggest, and a longer reach makes more of them.
MERGE_FRAMES = 8



# -- the forecast --------------------------------------------------------------------------------------

def extrapolate(viewer: Sequence[float], motion, planet: PlanetSettings) -> list[Viewer] | None:
    """The viewer's next HORIZON_STEPS positions from motion, (its last step, the change of step) as
    Lookahead.step returns it: second order, so an orbiting or turning camera is followed, not left on
    its tangent; first order after a jerk (a change of step over a quarter of the step), which is not a
    steady turn. None without motion, for a viewer standing still, or after a step longer than
    MAX_STEP_CHUNKS level-0 chunks (a jump)."""
    if motion is None:
        return None
    velocity, turn = motion
    speed = math.sqrt(sum(v * v for v in velocity))
    if not speed or speed > MAX_STEP_CHUNKS * chunk_edge(planet):
        return None
    if math.sqrt(sum(a * a for a in turn)) > 0.25 * speed:
        turn = (0.0, 0.0, 0.0)
    return [tuple(p + k * v + 0.5 * k * (k + 1) * a for p, v, a in zip(viewer, velocity, turn))
            for k in range(1, HORIZON_STEPS + 1)]


def hold_limit(lod: LodSettings) -> float:
    """How far (level-0 chunks, per axis) from the level-0 cube's centre the viewer may go while a
    switch is held: GRACE_CHUNKS past the planner's margin, but not out of the level-0 cube (at 1-4
    rings the grace would take it there; the planner's own margin may, at 1 ring)."""
    margin = replan_margin(lod)
    return max(margin, min(margin + GRACE_CHUNKS, float(lod.rings)))


def inside(viewer: Sequence[float], centre, planet: PlanetSettings, limit: float) -> bool:
    """Whether the viewer is less than `limit` level-0 chunks from `centre` (a level-0 cube's centre, in
    level-0 chunks) along every axis."""
    edge = chunk_edge(planet)
    return all(abs(float(v) / edge - c) < limit for v, c in zip(viewer, centre))


def merge_close_switches(switches: Sequence[Switch], viewers: Sequence[Viewer], centre, planet: PlanetSettings,
                         lod: LodSettings) -> tuple[list[Switch], tuple]:
    """Merge each forecast switch into the next where that comes within MERGE_FRAMES and the viewer
    (viewers: its forecast path, viewers[k - 1] at step k) is then still within the hold limit of the
    centre the first switches from (`centre` for the first: the shown plan's), so that hold can keep
    the plan through both.

    Returns (the switches kept, in order; the plans merged away from the first one kept, in order).
    All of those are returned, not only the last: in a chain of three close switches the planner may
    switch to the first or the second, and the look-ahead prepared neither."""
    limit = hold_limit(lod)
    kept, merged = list(switches), []
    k = 0
    while k + 1 < len(kept):
        (index, plan), (later, _) = kept[k], kept[k + 1]
        if later - index <= MERGE_FRAMES and inside(viewers[later - 1], centre, planet, limit):
            if k == 0:
                merged.append(plan)
            del kept[k]  # the later plan, reached from the same centre
            continue
        centre = snap_centre(viewers[index - 1], planet, lod.rings)  # the centre of the plan switched to
        k += 1
    return kept, tuple(merged)


# -- holding a switch ----------------------------------------------------------------------------------

def hold_decision(merged: bool, next_plan: bool, ready: bool, viewer: Sequence[float], last_viewer,
                  centre, planet: PlanetSettings, lod: LodSettings) -> bool:
    """Whether a switch the planner would make now waits a frame, by what it switches to: a plan merged
    into the next forecast one (merged) waits for that one; the next forecast plan (next_plan) waits
    while it is not ready, unless the next frame's viewer (extrapolated from last_viewer, the viewer of
    the last frame) would leave the snapping cell, where a plan held on would jump past this plan to
    one nothing was staged for; any other plan goes ahead. Either waits only while the viewer is within
    hold_limit of the shown plan's centre (in level-0 chunks), deep inside the level-0 cube."""
    if not merged:
        if not next_plan or ready:
            return False
        if last_viewer is not None:
            ahead = [2 * float(v) - w for v, w in zip(viewer, last_viewer)]
            if snap_centre(ahead, planet, lod.rings) != snap_centre(viewer, planet, lod.rings):
                return False
    return inside(viewer, centre, planet, hold_limit(lod))


def is_one_of(plans, plan) -> bool:
    """Whether `plan` is one of `plans`, by identity (plans are big sets: equality would compare them)."""
    return any(p is plan for p in plans)


# -- state ---------------------------------------------------------------------------------------------

class Lookahead:
    """One planet's look-ahead: the viewer's last position and step, this frame's forecast and work,
    the store and the jobs in flight that fill it, and counters for tests and benchmarks."""

    def __init__(self, store: MeshStore | None = None, masks: PlanCache | None = None,
                 motion: ViewerMotion | None = None) -> None:
        # The stream's store and transition-mask cache (schedule/store.py), which the look-ahead fills
        # and reads; a look-ahead of its own (tests) makes its own.
        self.store = store if store is not None else MeshStore()
        self.pieces = self.store.pieces  # ChunkKey -> RegionPiece of a stored mesh (see MeshStore)
        self.motion = motion if motion is not None else ViewerMotion()  # the viewer's last position and step
        # Frames since the shown plan last switched (refresh keeps count). The first forecast, like the
        # frame after a switch, makes only the next plan's lists.
        self.since_switch = 1
        # This frame's forecast: the viewer's path, the switches on it, the plans merged into the next.
        self._viewers: list[Viewer] = []
        self.switches: list[Switch] = []
        self.merged: tuple = ()
        self._orders: list[list[Item]] = []  # per forecast plan, what it still needs (work_lists)
        self._quota = 0  # chunks this frame must still make (frame_quota)
        self.held = 0  # frames the current switch has been held back
        self.holds = 0  # frames held in all
        self.merges = 0  # switches merged into the next
        self.unstaged = 0  # regions the next switch still needs filled (stage_regions counts them)
        # Whether the jobs in flight (the store's, which prefetch submits) make any chunk the next
        # forecast plan needs, as of the last job this look-ahead submitted or took in.
        self._flying_next_noted = False
        self._masks = masks if masks is not None else PlanCache(8)  # per plan and transition_cells
        self._derived = PlanCache(16)  # per plan and shown plan: rebuilt chunks, changing regions
        self._groups = PlanCache(4)  # per plan: its keys by region
        self._lists: dict = {}  # id(plan) -> (plan, plan_items, the state they were made for)
        self._blocked: dict = {}  # plan number -> (state, region -> the first (key, mask) it waits for)

    # -- forecast ----------------------------------------------------------------------------------

    def step(self, viewer: Sequence[float]) -> tuple | None:
        """See ViewerMotion.step (the stream records its viewer so; a look-ahead of its own too)."""
        return self.motion.step(viewer)

    @property
    def last_viewer(self) -> Viewer | None:
        return self.motion.last_viewer

    def forecast(self, stream, viewer: Sequence[float], motion, planet: PlanetSettings, lod: LodSettings,
                 since_switch: int = 2, deadline: float | None = None) -> None:
        """Forecast the next plans (self.switches) from the viewer and its motion (see step and
        extrapolate), merge close ones, and plan this frame's work (plan_frame).

        since_switch: frames since the plan last switched. The switch frame is the costliest: it
        forecasts only the next plan and works from its lists as made before the switch. The frame after
        remakes those lists (the shown chunks changed) and stages; the plan after next waits one more.
        deadline (a perf_counter time): a plan whose list is still to make after it waits for a later
        call (plan_frame); live mode's ticks keep their budget so.
        """
        self.store.reset_for(planet)
        self.switches, self._orders, self._quota = [], [], 0
        viewers = extrapolate(viewer, motion, planet)
        if viewers is None:
            return
        self._viewers = viewers
        limit = 1 if since_switch < 2 else MAX_PLANS
        switches = stream.planner.forecast(viewers, planet, lod, limit=limit + 1)
        switches, merged = merge_close_switches(switches, viewers, stream.planner.centre, planet, lod)
        self.merges += sum(1 for p in merged if not is_one_of(self.merged, p))
        self.merged = merged
        self.switches = switches[:limit]
        self.plan_frame(stream, planet, lod, settle=since_switch == 0, whole=limit == MAX_PLANS, deadline=deadline)

    def _merge_close(self, switches: list, centre, planet: PlanetSettings, lod: LodSettings) -> tuple:
        """merge_close_switches along this forecast's viewer path, in place; returns the plans merged."""
        switches[:], merged = merge_close_switches(switches, self._viewers, centre, planet, lod)
        return merged

    def plan_frame(self, stream, planet: PlanetSettings, lod: LodSettings, settle: bool = False,
                   whole: bool = True, deadline: float | None = None) -> None:
        """This frame's work lists (work_lists) and quota (frame_quota). Each plan's list (plan_items)
        is made once while the shown chunks stand; on a switch frame (settle) only lists made before
        are used, and a plan new to the forecast waits for the next frame. Drops from the store what no
        forecast plan needs (only when `whole`: forecast as far as it goes). With a `deadline`, a call
        makes one list at most, none after it: the others wait for a later call, as on a switch frame."""
        # What the lists depend on: the shown plan, its valid chunks, the settings. While the shown plan's
        # own chunks still stream in (live mode), lists made since it began stand (work_lists passes
        # what came in since): remade every tick, they would cost live mode's ticks most of their time.
        state = (id(stream.plan), id(stream.settings), stream.edited, lod.transition_cells,
                 -1 if stream.pending else len(stream.valid))
        lists, remade = [], False
        for index, plan in self.switches:
            entry = self._lists.get(id(plan))
            if entry is None or entry[0] is not plan or (entry[2] != state and not settle):
                if settle or (deadline is not None and (remade or time.perf_counter() > deadline)):
                    whole = False  # the store keeps what the plans without lists may need
                    lists.append(())
                    continue
                masks = self.masks_for(plan, lod.transition_cells)
                items = plan_items(plan, stream.plan, self._viewers[index - 1], planet, masks,
                                   self._rebuilt(stream, plan, masks))
                entry = self._lists[id(plan)] = (plan, items, state)
                remade = True
            lists.append(entry[1])
        if remade and whole:
            self._lists = {id(p): self._lists[id(p)] for _, p in self.switches if id(p) in self._lists}
            self.store.keep_only({item for items in lists for item in items})
        self._orders = work_lists(lists, self.store, self._flying,
                                  stream.valid if settle or stream.pending else frozenset(), stream.chunks)
        self._quota = frame_quota(self.switches, self._orders)

    def frames_to(self, index: int) -> int:
        """See frames_to (module level); scene_writer paces its region fills with it."""
        return frames_to(index)

    # -- hold --------------------------------------------------------------------------------------

    def hold(self, stream, viewer: Sequence[float], planet: PlanetSettings, lod: LodSettings, worker,
             until: float | None = None) -> bool:
        """Whether this frame keeps the plan shown although the planner would switch (hold_decision),
        for at most MAX_HOLD_FRAMES frames in a row. A switch to the next forecast plan first takes in
        the jobs in flight where they make everything it still lacks, waiting until `until` (a
        perf_counter time) at most: the switch is held when they are not done by then."""
        planner = stream.planner
        held, self.held = self.held, 0
        if not self.switches or held >= MAX_HOLD_FRAMES:
            return False
        now = planner.forecast([viewer], planet, lod, limit=1)
        if not now or now[0][1] == planner.plan:
            return False  # no switch, or one that changes nothing shown (no chunks either side)
        target = now[0][1]
        merged = is_one_of(self.merged, target)
        next_plan = not merged and target is self.switches[0][1]
        if next_plan and self._flying_next and self._job_completes_next():
            self.gather(worker, until)  # they hold the last chunks the switch waits for; else they run on
        if not hold_decision(merged, next_plan, next_plan and self.ready(stream), viewer, self.last_viewer,
                             planner.centre, planet, lod):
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
        only later plans' chunks do not keep the switch waiting)."""
        chunks_in = self.store.has_all(self._orders[0] if self._orders else ())
        return chunks_in and not self.unstaged and not self._flying_next

    # -- regions to stage --------------------------------------------------------------------------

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
        before = masks_before = None  # the plan it switches from, when not the shown one: plan 0
        derived = ("regions", len(stream.valid))
        if n:
            before = self.switches[0][1]
            masks_before = self.masks_for(before, cells)
            regions = self._derived.get(derived, (plan, before, stream.plan),
                                        lambda: regions_between(before, masks_before, plan, masks))
        else:
            regions = self._derived.get(derived, (plan, stream.plan), lambda: changing_regions(
                plan, stream.plan, self._rebuilt(stream, plan, masks), stream.chunks, stream.valid))
        state = (id(plan), id(before), id(stream.plan), stream.changes)
        found = self._blocked.get(n)
        if found is None or found[0] != state:
            found = self._blocked[n] = (state, {})
        blocked = found[1]
        store, chunks, valid = self.store, stream.chunks, stream.valid
        empty, stored = store.empty, store.meshes
        ready, waiting = {}, 0
        for region in regions:
            if region in skip:
                continue
            item = blocked.get(region)
            if item is not None and item[0] not in empty and item not in stored:
                waiting += 1  # still waiting for the chunk it waited for last time
                continue
            meshes, item = region_meshes(self._keys_in(plan, region), masks, store, chunks, valid,
                                         before, masks_before)
            if meshes is None:
                blocked[region] = item
                waiting += 1
                continue
            if not meshes:
                continue  # nothing left to show there: the switch removes the region's object
            if n:
                now, item = region_meshes(self._keys_in(before, region), masks_before, store, chunks, valid)
                if now is None:
                    blocked[region] = item
                    waiting += 1
                    continue
            else:
                now = [chunks[k] for k in sorted(stream.by_region.get(region, ()))]
            if len(now) != len(meshes) or any(a is not b for a, b in zip(now, meshes)):
                ready[region] = tuple(meshes)
        return ready, waiting

    def _keys_in(self, plan: frozenset[ChunkKey], region: RegionKey) -> Sequence[ChunkKey]:
        """The plan's keys in a region, in key order."""
        return self._groups.get("by region", (plan,), lambda: group_by_region(plan)).get(region, ())

    def masks_for(self, plan: frozenset[ChunkKey], cells: bool) -> dict[ChunkKey, int]:
        """The plan's transition masks (all 0 without transition cells), computed once per plan object:
        the stream asks again for the plan a forecast already needed. Read-only."""
        return plan_masks(self._masks, plan, cells)

    def _rebuilt(self, stream, plan: frozenset[ChunkKey], masks: dict[ChunkKey, int]) -> tuple[ChunkKey, ...]:
        """rebuilt() for the shown chunks, once while `plan` and the shown plan stand."""
        return self._derived.get(("rebuilt", len(stream.valid)), (plan, stream.plan),
                                 lambda: rebuilt(plan, stream.valid, stream.chunks, masks))

    # -- jobs --------------------------------------------------------------------------------------

    def prefetch(self, stream, worker, planet: PlanetSettings, deadline: float | None = None,
                 prepare=pieces_with_triangles) -> None:
        """Submit this frame's quota of the forecast plans' chunks (the work lists, the next plan's
        first) as one job, after taking in the jobs of earlier frames that are done (gather). A job
        runs on while the frame ends and the next one plans, forecasts and fills regions; a switch that
        needs its chunks waits for it. This waits until `deadline` (a perf_counter time) at most: a job
        not finished then runs on, and this frame's job queues behind it, so the generator never idles
        between jobs (a switch frame, or the first frames of a camera that starts moving, where every
        job is big); with MAX_JOBS in flight it submits nothing. Only the quota: making more in frames
        that have time costs more than it saves (small batches, and chunks for plans that may not
        come). prepare: the jobs' prepare function (live mode's makes the pieces' edges too)."""
        store = self.store
        done = store.gather(worker, deadline)
        self._note_flying()
        if not done and len(store.jobs) >= MAX_JOBS:
            return  # the generator is behind: nothing more until it catches up
        flying = store.flying
        batch = [item for order in self._orders for item in order if not store.has(*item) and item not in flying]
        batch = batch[: max(0, self._quota)]
        self._quota -= len(batch)
        if batch:
            store.submit(worker, batch, planet, prepare)
            self._note_flying()

    def gather(self, worker, until: float | None = None) -> bool:
        """The store's jobs in flight taken in (MeshStore.gather), as this look-ahead notes them."""
        done = self.store.gather(worker, until)
        self._note_flying()
        return done

    @property
    def _jobs(self) -> list:
        return self.store.jobs

    @property
    def _flying(self) -> frozenset:
        return self.store.flying

    @property
    def _flying_next(self) -> bool:
        """Whether the jobs in flight make a chunk the next plan needs (none once they are all in,
        whoever took them in)."""
        return self._flying_next_noted and bool(self.store.jobs)

    def _note_flying(self) -> None:
        self._flying_next_noted = bool(self._orders) and not self.store.flying.isdisjoint(self._orders[0])
