"""Per-planet streaming state, pure Python: which chunks are shown, which are valid for the current
plan and settings, which are still being generated, and which old ones may go without opening a hole.

The synchronous refresh and the live timer both drive this; only scene_writer.py touches Blender.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field

from ..core.chunks import ChunkKey
from ..core.edits import stale_keys
from ..core.regions import RegionPiece, region_of, region_pieces
from ..core.settings import PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import Planner, diff
from .drops import DropIndex
from .lookahead import Lookahead
from .motion import ViewerMotion
from .store import MeshStore, PlanCache, plan_masks

# A live switch is shown complete before the next plan begins (PlanetStream.finishing), unless it takes
# longer than this: over twice the slowest switch of the orbit at voxel 64 on a 2-core CPU (1.5 s).
FINISH_LIMIT_S = 4.0
REMOVALS_BETWEEN_CHECKS = 64  # leftovers drop_ready removes between looks at the clock


@dataclass
class PlanetStream:
    uid: str
    planner: Planner = field(default_factory=Planner)
    settings: PlanetSettings | None = None  # what `valid` chunks were generated with
    plan: frozenset[ChunkKey] = frozenset()
    transitions: dict[ChunkKey, int] = field(default_factory=dict)  # the plan's transition-face masks
    transitions_of: tuple = ()  # the (plan, transition_cells) they were computed for
    chunks: dict[ChunkKey, ChunkMesh] = field(default_factory=dict)  # shown now (valid or leftover)
    valid: set[ChunkKey] = field(default_factory=set)  # shown and right for (settings, plan)
    current: set[ChunkKey] = field(default_factory=set)  # shown and made with `settings` (any plan's)
    pending: set[ChunkKey] = field(default_factory=set)  # in the plan, still being generated
    tag: object = None  # identifies the current job; results with another tag are stale
    job: object = None  # the live job for the current plan (a gpu.jobs.JobHandle)
    rewrite_all: bool = True  # the scene's region objects may not match `chunks` (new state, undo, load)
    error: str | None = None  # why the last update failed (shown in the panel)
    touched: set = field(default_factory=set)  # regions still to rewrite (live mode spreads writes)
    by_region: dict = field(default_factory=dict)  # RegionKey -> set of shown keys with triangles
    triangles: int = 0  # total over shown chunks, kept up to date
    pieces: dict = field(default_factory=dict)  # ChunkKey -> RegionPiece of the shown mesh, made on first write
    # Meshes not shown now that a plan may take (made ahead, or shown before), and the plans' masks.
    store: MeshStore = field(default_factory=MeshStore)
    plan_masks: PlanCache = field(default_factory=lambda: PlanCache(8))
    motion: ViewerMotion = field(default_factory=ViewerMotion)  # the viewer's last position and step
    lookahead: Lookahead = field(init=False)  # forecasts the plans ahead and fills the store for them
    staged: dict = field(default_factory=dict)  # (RegionKey, id(plan)) -> (mesh name, meshes, plan): filled ahead
    swapped: int = 0  # region writes that swapped in a staged mesh, for tests and benchmarks
    made_ahead: int = 0  # chunks live switches took from the look-ahead's store, for tests and benchmarks
    objects: int | None = None  # region objects in the scene after the last write (refresh reports it)
    changes: int = 0  # counts changes of `chunks`: what was derived from them stands while it stands
    staged_for: tuple = ()  # (forecast plan, shown plan, changes) the staged meshes were checked against
    edited: int = 0  # shown chunks made stale by edits (a new stamp, an undo), for tests and benchmarks
    drops: DropIndex = field(default_factory=DropIndex)  # which leftover chunks may go, as chunks arrive
    arrivals: list = field(default_factory=list)  # keys arrived since drop_ready last told the index
    began_at: float = 0.0  # perf_counter() when the current plan began (finishing)
    writes_waited: bool = False  # the last timed region write call wrote none: the next one must
    # perf_counter() of the last settings edit not shown yet (a planet not live: the live timer
    # regenerates it once the edits pause); None once a refresh or the timer has shown it
    edited_at: float | None = None

    def __post_init__(self) -> None:
        self.lookahead = Lookahead(self.store, self.plan_masks, self.motion)

    def masks_for(self, plan: frozenset[ChunkKey], transition_cells: bool) -> dict[ChunkKey, int]:
        """The plan's transition masks, made once per plan object (shared with the look-ahead)."""
        return plan_masks(self.plan_masks, plan, transition_cells)

    def begin(self, plan: frozenset[ChunkKey], planet: PlanetSettings, viewer,
              transition_cells: bool = True) -> list[ChunkKey]:
        """Start a new job for (plan, planet); returns the chunks to generate, nearest first.

        A chunk whose neighbours changed level is rebuilt too (its transition faces changed); its old
        mesh stays shown until the new one arrives.
        """
        if (planet == self.settings and not self.pending and plan == self.plan
                and (plan, transition_cells) == self.transitions_of):
            return []  # nothing moved: every chunk of the plan is in (most frames of a moving viewer)
        if planet != self.settings:
            if self.settings is not None and planet.base == self.settings.base:
                # Only the edits changed: the chunks they reach are stale, every other one stands.
                stale = stale_keys(self.current, self.settings.edits, planet.edits, planet.voxel_size)
                self.edited += len(stale & self.valid)
                self.valid -= stale
                self.current -= stale
                self.changes += 1  # what was staged from the old chunks is checked again
            else:
                self.valid.clear()  # everything shown was made with other settings
                self.current.clear()
                self.pieces.clear()  # their region frames and attributes follow the settings
            self.settings = planet
        if (plan, transition_cells) != self.transitions_of:  # the masks depend on the plan alone
            self.transitions = self.masks_for(plan, transition_cells)  # shared, read-only
            self.transitions_of = (plan, transition_cells)
        # An empty chunk stays empty whatever its faces: transition cells only read its own samples.
        self.valid = {k for k in self.valid & plan
                      if self.chunks[k].transitions == self.transitions[k] or not self.chunks[k].vertex_count}
        self.plan = plan
        step = diff(frozenset(self.valid), plan, viewer, planet)
        self.pending = set(step.to_build)
        self.drops.invalidate()  # other leftovers, other pending chunks
        self.arrivals.clear()
        self.tag = self.tag_for(planet, plan, transition_cells)
        self.began_at = time.perf_counter()
        return list(step.to_build)

    def finishing(self, planet: PlanetSettings, transition_cells: bool, now: float | None = None) -> bool:
        """Whether the switch under way should be shown complete before a new plan replaces it. A camera
        that keeps moving while the planet is behind (generating, or writing regions) changes the plan
        before each switch shows, and a planet that always began again would show a mix of old and new
        chunks, never a whole plan, for as long as the camera moved. So while only the viewer moved
        (the same settings) the switch finishes first, and the next begins from wherever the viewer
        is then. New settings or a sculpt stroke begin at once, and so does a failed job; a switch
        not shown within FINISH_LIMIT_S gives way (something is stuck: the planet must follow)."""
        if self.error or planet != self.settings or self.transitions_of[1:] != (transition_cells,):
            return False
        if self.complete and not self.touched:
            return False
        now = time.perf_counter() if now is None else now
        return now - self.began_at < FINISH_LIMIT_S

    def reusable(self, planet: PlanetSettings) -> dict[ChunkKey, ChunkMesh]:
        """The shown chunks that stand for `planet`: all of them for the same settings, those no changed
        edit reaches when only the edits differ, none otherwise."""
        if self.settings is None:
            return {}
        if planet == self.settings:
            return self.chunks
        if planet.base != self.settings.base:
            return {}
        stale = stale_keys(self.chunks, self.settings.edits, planet.edits, planet.voxel_size)
        return {k: m for k, m in self.chunks.items() if k not in stale}

    def tag_for(self, planet: PlanetSettings, plan: frozenset[ChunkKey], transition_cells: bool) -> tuple:
        """The job tag of (settings, plan): results carrying another tag are stale."""
        return (self.uid, planet, plan, transition_cells)

    def transitions_for(self, keys: list[ChunkKey]) -> list[int]:
        """The transition masks to generate `keys` with, for the current plan."""
        return [self.transitions[k] for k in keys]

    def take_made(self, todo: list[ChunkKey], worker, prepared=None) -> tuple[list[ChunkMesh], list[ChunkKey]]:
        """(meshes made before for the chunks to build: `prepared` (a background build's), then the
        store's, those of its jobs in flight included; the chunks still to generate)."""
        store = self.store
        store.reset_for(self.settings)
        ready = []
        if prepared:
            made = MeshStore(capacity=len(prepared))
            made.put(prepared)
            ready, todo = made.take(todo, self.transitions)
        more, todo = store.take(todo, self.transitions)
        ready += more
        if todo and store.making(todo, self.transitions):
            store.gather(worker)  # the last look-ahead job holds some of them
            more, todo = store.take(todo, self.transitions)
            ready += more
        return ready, todo

    def arrive(self, meshes: list[ChunkMesh], pieces: Iterable[RegionPiece] = ()) -> set:
        """Record generated chunks of the current job; returns the regions to rewrite. pieces: region
        pieces made of some of the meshes already (on the generator thread: pieces_with_triangles)."""
        touched = set()
        for mesh in meshes:
            if mesh.key not in self.pending:
                continue  # from an older job with the same tag: already counted
            self.pending.discard(mesh.key)
            self.arrivals.append(mesh.key)
            shown_before = self._remove(mesh.key)
            self.chunks[mesh.key] = mesh
            self.changes += 1
            self.triangles += mesh.triangle_count
            if mesh.triangle_count:
                self.by_region.setdefault(region_of(mesh.key), set()).add(mesh.key)
            self.valid.add(mesh.key)
            self.current.add(mesh.key)
            if mesh.triangle_count or shown_before:  # an empty chunk changes nothing in the scene
                touched.add(region_of(mesh.key))
        for piece in pieces:
            if self.chunks.get(piece.source.key) is piece.source:
                self.pieces[piece.source.key] = piece
        return touched

    def pieces_of(self, keys) -> list[RegionPiece]:
        """The shown chunks' shares of their region meshes, in order (each made once per chunk mesh)."""
        stale = []
        for key in keys:
            mesh = self.chunks[key]
            if (piece := self.pieces.get(key)) is not None and piece.source is mesh:
                continue
            piece = self.store.pieces.pop(key, None)  # made when its region was staged
            if piece is not None and piece.source is mesh:
                self.pieces[key] = piece
            else:
                stale.append(key)
        self.pieces.update(zip(stale, region_pieces([self.chunks[k] for k in stale], self.settings)))
        return [self.pieces[k] for k in keys]

    def _remove(self, key: ChunkKey) -> bool:
        """Forget a chunk (its mesh, and its region piece, kept with the look-ahead's recent meshes
        while they stand for the settings); returns whether it had triangles in the scene."""
        old = self.chunks.pop(key, None)
        piece = self.pieces.pop(key, None)
        if old is None:
            return False
        if key in self.current:
            self.current.discard(key)
            self.store.remember((old,), self.settings, (piece,))
        self.changes += 1
        self.triangles -= old.triangle_count
        region = region_of(key)
        keys = self.by_region.get(region)
        if keys is not None:
            keys.discard(key)
            if not keys:
                del self.by_region[region]
        return old.triangle_count > 0

    def drop_ready(self, deadline: float | None = None) -> set:
        """Remove leftover chunks whose replacements are all in; returns the regions to rewrite.
        deadline: with one, the drop index (built once per plan) is built where it fits before the
        deadline, from the second call after the plan began (DropIndex.fits), and the leftovers still
        to remove at the deadline go on a later call (a whole plan's leftovers take milliseconds)."""
        if len(self.chunks) == len(self.valid):  # valid is a subset of chunks: nothing left over
            self.arrivals.clear()
            return set()
        if not self.drops.built:  # lod.droppable's rule, then kept up to date with the arrivals
            leftovers = set(self.chunks) - self.valid
            if not self.drops.fits(len(leftovers) + len(self.pending), deadline):
                return set()
            self.drops.build(leftovers, self.pending)
            self.arrivals.clear()  # the build counted only what is still pending
        for key in self.arrivals:
            self.drops.arrived(key)
        self.arrivals.clear()
        gone = [k for k in self.drops.take_free() if k in self.chunks and k not in self.valid]
        touched = set()
        for start in range(0, len(gone), REMOVALS_BETWEEN_CHECKS):
            if start and deadline is not None and time.perf_counter() > deadline:
                self.drops.give_back(gone[start:])
                break
            touched.update(region_of(k) for k in gone[start : start + REMOVALS_BETWEEN_CHECKS] if self._remove(k))
        return touched

    def drop_leftovers(self) -> set:
        """Once the whole plan is in (nothing pending): remove every leftover, what drop_ready would
        free one by one as chunks arrive; returns the regions to rewrite."""
        gone = [k for k in self.chunks if k not in self.valid] if not self.pending else []
        self.arrivals.clear()
        return {region_of(k) for k in gone if self._remove(k)}

    @property
    def complete(self) -> bool:
        return not self.pending and len(self.chunks) == len(self.valid)  # valid is a subset of chunks


_streams: dict[str, PlanetStream] = {}


def stream_for(uid: str) -> PlanetStream:
    stream = _streams.get(uid)
    if stream is None:
        stream = _streams[uid] = PlanetStream(uid)
    return stream


def existing_stream(uid: str) -> PlanetStream | None:
    return _streams.get(uid)


def forget(uid: str) -> None:
    stream = _streams.pop(uid, None)
    if stream is not None:
        if stream.job is not None:
            stream.job.cancel()
        stream.store.abandon()  # its job's meshes would wait in the worker for ever


def forget_all() -> None:
    for stream in _streams.values():
        stream.store.abandon()
    _streams.clear()


def all_streams() -> list[PlanetStream]:
    return list(_streams.values())
