"""Look-ahead: generate the chunks of the plans a moving viewer is about to reach, in the frames where
the plan stands still, so the frame that switches plans finds them ready. Pure Python (no bpy).

A viewer moving steadily (a camera animation, an orbit, a scrubbed timeline) re-plans every few frames,
and each re-plan needs a whole slab of new chunks at once: without look-ahead those frames cost many
times the others. The forecast extrapolates the viewer's last steps (extrapolate), asks the planner
which plans it would switch to (lod.Planner.forecast), merges switches that come close together
(merge_close_switches), and fills a store of chunk meshes for the next two, nearest first: each frame
its share of the work up to each switch (work_lists, frame_quota), as one job that runs on into the next
frame's planning (Lookahead.prefetch, Lookahead.gather). scene_writer.stage_regions fills the region
meshes those plans change the same way (Lookahead.next_regions), so a switch frame only swaps meshes
in; a switch whose work is not ready may be held back a few frames (hold_decision). Generation is
deterministic, so a chunk taken from the store is the very mesh the switch frame would have made; a
wrong forecast only costs the wasted work.

The module-level functions are the decisions, with explicit inputs and outputs; Lookahead keeps what
lasts from frame to frame (the store, the jobs in flight, the last viewer and step, the forecast of
this frame, counters) and memoises what is derived from plans (PlanCache).
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import islice
from operator import is_

import numpy as np

from ..core.chunks import ChunkKey, key_array
from ..core.edits import stale_keys
from ..core.regions import REGION_SHIFT, RegionKey, group_by_region, pieces_with_triangles, region_of
from ..core.rows import unique_rows
from ..core.settings import LodSettings, PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import chunk_edge, nearest_first, replan_margin, snap_centre, transition_masks

HORIZON_STEPS = 48  # viewer steps (frames) forecast ahead
MAX_PLANS = 2  # future plans prefetched at once
MAX_STEP_CHUNKS = 4.0  # a step longer than this many level-0 chunks is a jump, not motion: no forecast
STORE_CHUNKS = 4096  # meshes the store keeps (and region pieces with them)
# Meshes shown before (dropped, or replaced for new transition faces) that the store keeps for the
# viewer coming back: a scrubbed timeline, or the coarse chunk ahead of a camera shown again behind
# it. Oldest first out, past either bound (about 60 MB of meshes at the triangle bound).
RECENT_CHUNKS = 8192
RECENT_TRIANGLES = 2_000_000
MAX_QUOTA = 40  # chunks one frame makes at most, however close a forecast switch: the switch may not
# come, and one that is not ready waits a few frames instead (hold_decision)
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

Viewer = tuple[float, float, float]
Item = tuple[ChunkKey, int]  # a chunk to make: its key and its transition mask
EMPTY = -1  # the mask an empty mesh is kept under among the recent ones: it serves every mask
Switch = tuple[int, frozenset[ChunkKey]]  # a forecast switch: (the viewer step that makes it, its plan)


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


# -- each frame's work ---------------------------------------------------------------------------------

def region_by_region(keys: Sequence[ChunkKey]) -> list[ChunkKey]:
    """The keys grouped by region, regions in the order of their first key, keys in order within each.

    Made in this order, the chunks complete one region after another, and stage_regions fills each
    region as soon as it is complete, a few every frame. Made nearest first across regions, nearly
    every region would wait for its last chunk until the last frames before the switch. In numpy: a
    forecast plan has a thousand keys and more, and live mode forecasts every tick."""
    keys = list(keys)
    if len(keys) < 2:
        return keys
    arr = key_array(keys)
    arr[:, 1:] >>= REGION_SHIFT  # each key's region
    first, inverse = unique_rows(arr)
    place = np.empty(len(first), dtype=np.int64)
    place[np.argsort(first)] = np.arange(len(first))  # regions in the order of their first key
    return [keys[i] for i in np.argsort(place[inverse], kind="stable").tolist()]


def rebuilt(plan: frozenset[ChunkKey], valid, chunks: dict[ChunkKey, ChunkMesh],
            masks: dict[ChunkKey, int]) -> tuple[ChunkKey, ...]:
    """Chunks shown now (valid, with their meshes in `chunks`) that the plan keeps but with other
    transition faces, so its switch rebuilds them; in key order. Empty meshes are not rebuilt."""
    return tuple(sorted(k for k in plan & valid if chunks[k].transitions != masks[k] and len(chunks[k].positions)))


def plan_items(plan: frozenset[ChunkKey], shown: frozenset[ChunkKey], viewer: Sequence[float],
               planet: PlanetSettings, masks: dict[ChunkKey, int], rebuilt_keys: Sequence[ChunkKey]) -> list[Item]:
    """Everything the switch from the shown plan to `plan` makes, as (key, mask): the chunks it adds,
    nearest to the viewer where it switches first, and the chunks it rebuilds (rebuilt_keys), grouped
    region by region (each rebuilt chunk joins its region's group)."""
    keys = nearest_first(plan - shown, viewer, planet)
    return [(k, masks[k]) for k in region_by_region(keys + tuple(rebuilt_keys))]


def work_lists(lists: Sequence[Sequence[Item]], store: PrefetchStore, flying, valid=frozenset(),
               chunks: dict[ChunkKey, ChunkMesh] | None = None) -> list[list[Item]]:
    """Per forecast plan, what of its list (plan_items) is still to make, in order: neither in the
    store nor in a job in flight (flying), nor in an earlier plan's list. Lists made before the plan
    shown now switched in pass that plan's valid keys and shown meshes (valid, chunks): what is shown
    since with the same faces, or empty, is left out too."""
    seen: set = set()
    empty, stored = store.empty, store.meshes
    orders = []
    for items in lists:
        order = []
        for item in items:
            if item in seen or item[0] in empty or item in stored or item in flying:
                continue
            seen.add(item)
            if item[0] in valid:
                mesh = chunks[item[0]]
                if mesh.transitions == item[1] or not mesh.vertex_count:
                    continue
            if store.recall(item):  # shown before: in the store again, nothing to make
                continue
            order.append(item)
        orders.append(order)
    return orders


def frames_to(index: int) -> int:
    """Frames, this one included, to have a forecast switch ready in: up to the switch (index: the
    viewer step that makes it). The grace a switch may be held for is kept for bursts the forecast did
    not see coming."""
    return max(1, index)


def frame_quota(switches: Sequence[Switch], orders: Sequence[Sequence[Item]]) -> int:
    """How many chunks this frame makes (orders: per forecast plan, what it still needs beyond the
    earlier plans, as work_lists gives it): enough for every plan to be ready by its switch if each
    frame up to it makes as many, so the work spreads evenly; at most MAX_QUOTA."""
    quota = cumulative = 0
    for (index, _), order in zip(switches, orders):
        cumulative += len(order)
        quota = max(quota, -(-cumulative // frames_to(index)))
    return min(quota, MAX_QUOTA)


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


# -- the regions a switch changes ----------------------------------------------------------------------

def changing_regions(plan: frozenset[ChunkKey], shown: frozenset[ChunkKey], rebuilt_keys, chunks,
                     valid) -> list[RegionKey]:
    """Regions whose content the switch from the shown plan to `plan` may change: those of chunks it
    adds, drops or rebuilds with other transition faces (rebuilt_keys), or of leftovers still shown
    (in `chunks`, not `valid`); in order."""
    keys = (plan - shown) | (shown - plan) | set(rebuilt_keys)
    keys |= set(chunks) - valid
    return sorted({region_of(k) for k in keys})


def regions_between(before: frozenset[ChunkKey], masks_before: dict[ChunkKey, int], plan: frozenset[ChunkKey],
                    masks: dict[ChunkKey, int]) -> list[RegionKey]:
    """Regions whose content may differ between two plans: of chunks only one has, or both with other
    transition faces; in order."""
    keys = set(plan - before) | (before - plan)
    keys.update(k for k in plan & before if masks[k] != masks_before[k])
    return sorted({region_of(k) for k in keys})


def region_meshes(keys: Sequence[ChunkKey], masks: dict[ChunkKey, int], store: PrefetchStore, chunks, valid,
                  before=None, masks_before=None) -> tuple[list[ChunkMesh] | None, Item | None]:
    """The meshes with triangles a region shows once a plan (with these masks; keys: its keys in the
    region, in key order) is shown, from the shown chunks (chunks, valid) and the store: (meshes, None),
    or (None, the first (key, mask) still to make). With `before` (the next forecast plan, and its masks),
    for the plan after it: a key `before` has shows what `before` will show with that key, where the
    faces agree, and the other keys come from the store."""
    empty, stored = store.empty, store.meshes
    meshes = []
    for key in keys:
        mask, mesh = masks[key], None
        if before is not None and key in before:
            mesh = _next_mesh(key, masks_before[key], store, chunks, valid)
            if mesh is not None and mesh.vertex_count and mesh.transitions != mask:
                mesh = None
        elif before is None and key in valid:
            mesh = chunks[key]
            if mesh.vertex_count and mesh.transitions != mask:
                mesh = None
        if mesh is None:
            mesh = empty.get(key) or stored.get((key, mask))
            if mesh is None:
                return None, (key, mask)
        if mesh.triangle_count:
            meshes.append(mesh)
    return meshes, None


def _next_mesh(key: ChunkKey, mask: int, store: PrefetchStore, chunks, valid) -> ChunkMesh | None:
    """The mesh a chunk of the next plan will show with `mask`: shown now if alike, else stored."""
    if key in valid:
        mesh = chunks[key]
        if not mesh.vertex_count or mesh.transitions == mask:
            return mesh
    return store.empty.get(key) or store.meshes.get((key, mask))


# -- state ---------------------------------------------------------------------------------------------

class PrefetchStore:
    """Chunk meshes generated ahead of need, by (key, transition mask), for one planet's settings.

    An empty chunk is stored once for every mask: transition cells read only its own samples, so it
    is empty whatever its faces."""

    def __init__(self, capacity: int = STORE_CHUNKS, recent_chunks: int = RECENT_CHUNKS,
                 recent_triangles: int = RECENT_TRIANGLES) -> None:
        self.capacity = capacity
        self.settings: PlanetSettings | None = None
        self.meshes: dict[tuple[ChunkKey, int], ChunkMesh] = {}
        self.empty: dict[ChunkKey, ChunkMesh] = {}
        # Meshes shown before (see PlanetStream._remove), by (key, mask) (an
        # empty one by (key, EMPTY)), oldest first: recall() puts them back in the store when a plan
        # needs them again, and take() finds them, so nothing is made twice while they last.
        # (an OrderedDict: a dict's first item is found past the holes its removed ones left, so taking
        # the oldest out one at a time from a full dict costs more the more were taken)
        self.recent: OrderedDict[Item, ChunkMesh] = OrderedDict()
        self.recent_pieces: dict[Item, object] = {}  # their region pieces, where made
        # ChunkKey -> RegionPiece of a stored mesh (made with its job, for staging, or kept with a
        # recent mesh and handed back with it); Lookahead.pieces is this dict
        self.pieces: dict = {}
        self.recent_chunks, self.recent_triangles = recent_chunks, recent_triangles
        self._recent_triangles = 0
        self.recalled = 0  # meshes found among the recent ones, for tests and benchmarks

    def reset_for(self, planet: PlanetSettings) -> None:
        if planet != self.settings:
            if self.settings is not None and planet.base == self.settings.base:  # new edits: drop what they reach
                keys = {k for k, _ in self.meshes} | set(self.empty) | {m.key for m in self.recent.values()}
                stale = stale_keys(keys, self.settings.edits, planet.edits, planet.voxel_size)
                self.meshes = {km: m for km, m in self.meshes.items() if km[0] not in stale}
                self.empty = {k: m for k, m in self.empty.items() if k not in stale}
                self.recent = OrderedDict((item, m) for item, m in self.recent.items() if m.key not in stale)
                self.recent_pieces = {km: p for km, p in self.recent_pieces.items() if km in self.recent}
                self._recent_triangles = sum(m.triangle_count for m in self.recent.values())
            else:
                self.meshes.clear()
                self.empty.clear()
                self.recent.clear()
                self.recent_pieces.clear()
                self._recent_triangles = 0
            self.settings = planet

    def remember(self, meshes: Sequence[ChunkMesh], planet: PlanetSettings, pieces=None) -> None:
        """Keep meshes made with `planet` that are shown no more, for a plan that needs them again
        (only while they are the store's settings), with their region pieces where given (one per
        mesh, or None), so a mesh shown again needs none made."""
        if planet != self.settings:
            return
        recent, recent_pieces = self.recent, self.recent_pieces
        for mesh, piece in zip(meshes, pieces or [None] * len(meshes)):
            item = (mesh.key, mesh.transitions if mesh.vertex_count else EMPTY)
            old = recent.pop(item, None)
            if old is not None:
                self._recent_triangles -= old.triangle_count
            recent[item] = mesh
            self._recent_triangles += mesh.triangle_count
            if piece is not None and piece.source is mesh:
                recent_pieces[item] = piece
            else:
                recent_pieces.pop(item, None)
        while recent and (len(recent) > self.recent_chunks or self._recent_triangles > self.recent_triangles):
            item, oldest = recent.popitem(last=False)
            self._recent_triangles -= oldest.triangle_count
            recent_pieces.pop(item, None)

    def _recent_mesh(self, key: ChunkKey, mask: int) -> ChunkMesh | None:
        """A recent mesh for (key, mask), taken out of the recent ones (its piece back among the
        pieces); None without one."""
        item = (key, mask) if (key, mask) in self.recent else (key, EMPTY)
        mesh = self.recent.pop(item, None)
        if mesh is not None:
            self._recent_triangles -= mesh.triangle_count
            self.recalled += 1
            piece = self.recent_pieces.pop(item, None)
            if piece is not None:
                self.pieces[key] = piece
        return mesh

    def recall(self, item: Item) -> bool:
        """Put a recent mesh for (key, mask) back among the stored ones; whether there was one."""
        mesh = self._recent_mesh(*item) if self.recent else None
        if mesh is not None:
            self.put([mesh])
        return mesh is not None

    def has(self, key: ChunkKey, mask: int) -> bool:
        return key in self.empty or (key, mask) in self.meshes

    def has_all(self, items) -> bool:
        """Whether every (key, mask) of `items` is stored."""
        empty, stored = self.empty, self.meshes
        return all(item[0] in empty or item in stored for item in items)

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
        """(stored or recent meshes for keys with their masks, the keys still to generate), order kept."""
        found, missing = [], []
        recent = self.recent
        for key in keys:
            mesh = self.empty.pop(key, None) or self.meshes.pop((key, masks[key]), None)
            if mesh is None and recent:
                mesh = self._recent_mesh(key, masks[key])
            (missing if mesh is None else found).append(key if mesh is None else mesh)
        return found, missing

    def keep_only(self, wanted: set[Item]) -> None:
        """Forget what no forecast plan needs any more (the viewer turned, or passed them)."""
        keys = {k for k, _ in wanted}
        self.meshes = {km: m for km, m in self.meshes.items() if km in wanted}
        self.empty = {k: m for k, m in self.empty.items() if k in keys}


class PlanCache:
    """Values derived from plans, each made once while its plans stand.

    Plans are big immutable sets, so an entry is found by `what` and the plans' ids and checked by
    identity: equality would compare whole sets, and an id is reused once its object is gone (an entry
    keeps its plans alive, so its own ids stay theirs). A moving viewer asks about a few plans at a
    time, so the cache is cleared whole once it holds more than `size` entries."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.entries: dict = {}

    def get(self, what, plans: tuple, make: Callable[[], object]):
        key = (what, *map(id, plans))
        entry = self.entries.get(key)
        if entry is None or not all(map(is_, entry[0], plans)):
            if len(self.entries) > self.size:
                self.entries.clear()
            entry = self.entries[key] = (plans, make())
        return entry[1]


@dataclass(frozen=True)
class _Job:
    """A prefetch job in flight: where it was submitted, for which settings, and its (key, mask) items."""

    worker: object
    job_id: int
    planet: PlanetSettings
    items: frozenset


class Lookahead:
    """One planet's look-ahead: the viewer's last position and step, this frame's forecast and work,
    the store and the jobs in flight that fill it, and counters for tests and benchmarks."""

    def __init__(self) -> None:
        self.store = PrefetchStore()
        self.pieces = self.store.pieces  # ChunkKey -> RegionPiece of a stored mesh (see PrefetchStore)
        self.last_viewer: Viewer | None = None
        self.last_step: Viewer | None = None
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
        # The prefetch jobs in flight, oldest first (at most MAX_JOBS), and all their (key, mask) items:
        # they run on while the frame ends and the next one plans (see prefetch).
        self._jobs: list[_Job] = []
        self._flying: frozenset = frozenset()
        self._flying_next = False  # whether they make any chunk the next forecast plan needs
        self._masks = PlanCache(8)  # per plan and transition_cells: its transition masks
        self._derived = PlanCache(16)  # per plan and shown plan: rebuilt chunks, changing regions
        self._groups = PlanCache(4)  # per plan: its keys by region
        self._lists: dict = {}  # id(plan) -> (plan, plan_items, the state they were made for)
        self._blocked: dict = {}  # plan number -> (state, region -> the first (key, mask) it waits for)

    # -- forecast ----------------------------------------------------------------------------------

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
        return self._masks.get(cells, (plan,), lambda: transition_masks(plan) if cells else dict.fromkeys(plan, 0))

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
        if not self.gather(worker, deadline) and len(self._jobs) >= MAX_JOBS:
            return  # the generator is behind: nothing more until it catches up
        batch = [item for order in self._orders for item in order
                 if not self.store.has(*item) and item not in self._flying]
        batch = batch[: max(0, self._quota)]
        self._quota -= len(batch)
        if batch:
            job = worker.submit([k for k, _ in batch], planet, transitions=[m for _, m in batch], collect=True,
                                prepare=prepare)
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
