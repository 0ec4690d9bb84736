"""What a planet's stream keeps besides the chunks it shows: meshes made ahead of need and meshes shown
before (MeshStore), and values derived from plans, made once per plan (PlanCache). Pure Python (no bpy).
A refresh takes from the store before it generates; the look-ahead and live mode fill it."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import islice
from operator import is_

from ..core.chunks import ChunkKey
from ..core.edits import stale_keys
from ..core.settings import PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import transition_masks

STORE_CHUNKS = 4096  # meshes the store keeps (and region pieces with them)
# Meshes shown before (dropped, or replaced for new transition faces) that the store keeps for the
# viewer coming back: a scrubbed timeline, or the coarse chunk ahead of a camera shown again behind
# it. Oldest first out, past either bound (about 60 MB of meshes at the triangle bound).
RECENT_CHUNKS = 8192
RECENT_TRIANGLES = 2_000_000

Item = tuple[ChunkKey, int]  # a chunk to make: its key and its transition mask
EMPTY = -1  # the mask an empty mesh is kept under among the recent ones: it serves every mask


@dataclass(frozen=True)
class StoreJob:
    """A job in flight that fills the store: the worker it was submitted to, its handle, for which
    settings, and its (key, mask) items."""

    worker: object
    handle: object  # a gpu.jobs.JobHandle
    planet: PlanetSettings
    items: frozenset


class MeshStore:
    """A planet stream's chunk meshes not shown now, by (key, transition mask), for one planet's
    settings: those made ahead of need (by the look-ahead, or a background build) and those shown
    before, which a plan that needs them again takes back instead of making them anew.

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
        # Jobs in flight whose meshes come here (the look-ahead's), oldest first, and all their
        # (key, mask) items: they run on while a frame ends and the next one plans.
        self.jobs: list[StoreJob] = []
        self.flying: frozenset = frozenset()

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

    def submit(self, worker, items: Sequence[Item], planet: PlanetSettings, prepare) -> None:
        """Make these (key, mask) items on the generator, into the store (see gather)."""
        job = worker.submit([k for k, _ in items], planet, transitions=[m for _, m in items], prepare=prepare)
        self.jobs.append(StoreJob(worker, job, planet, frozenset(items)))
        self.flying = self.flying | self.jobs[-1].items

    def gather(self, worker, until: float | None = None) -> bool:
        """Wait for the jobs in flight, oldest first, and keep their meshes and region pieces (unless
        the planet's settings changed meanwhile). With `until` (a perf_counter time), wait no longer
        than that: returns False when a job is still running then (it runs on), else True."""
        while self.jobs:
            job = self.jobs[0]
            if until is not None and job.worker is worker and not job.handle.wait(until):
                return False
            del self.jobs[0]
            if job.worker is worker:  # else the generator was restarted, and the job is gone with it
                meshes, pieces = job.handle.collect_prepared()
                if job.planet == self.settings:
                    self.put(meshes)
                    self.keep_pieces(pieces)
            self.flying = frozenset().union(*(j.items for j in self.jobs))
        return True

    def making(self, keys, masks: dict[ChunkKey, int]) -> bool:
        """Whether a job in flight makes any of these keys (with these masks)."""
        flying = self.flying
        return bool(flying) and any((k, masks[k]) in flying for k in keys)

    def abandon(self) -> None:
        """Drop the jobs in flight unseen (the planet's stream is going away)."""
        for job in self.jobs:
            job.handle.cancel()
        self.jobs = []
        self.flying = frozenset()

    def keep_pieces(self, pieces) -> None:
        """Keep region pieces of stored meshes (by their mesh's key), bounded as the meshes are: oldest
        first, whether or not staging ever asks for them."""
        self.pieces.update((piece.source.key, piece) for piece in pieces)
        for key in list(islice(self.pieces, max(0, len(self.pieces) - self.capacity))):
            del self.pieces[key]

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


def plan_masks(cache: PlanCache, plan: frozenset[ChunkKey], cells: bool) -> dict[ChunkKey, int]:
    """The plan's transition masks (all 0 without transition cells), made once per plan object in
    `cache`: the stream and its look-ahead ask about the same plans. Read-only."""
    return cache.get(cells, (plan,), lambda: transition_masks(plan) if cells else dict.fromkeys(plan, 0))
