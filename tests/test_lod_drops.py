"""Plan diffs and hole-free drops: new chunks nearest first, an old chunk dropped only once every new
chunk overlapping it is in (lod.droppable), the drop index that answers the same as chunks arrive, and
exact integer keys.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from lod_cases import SETTINGS, band_points, covering_counts, scenes, viewers
from voxel_planets.core.chunks import CHUNK_CELLS, key_array
from voxel_planets.core.regions import region_of
from voxel_planets.core.settings import LodSettings
from voxel_planets.gpu.mesh import ChunkMesh
from voxel_planets.lod import (
    diff,
    droppable,
    nearest_first,
    overlap_index_pairs,
    overlap_pairs,
    overlapping,
    plan,
    replacements,
)
from voxel_planets.schedule.drops import DropIndex
from voxel_planets.schedule.stream import PlanetStream

# ---------------------------------------------------------------- diff and hole-free drops


def boxes(keys) -> tuple[np.ndarray, np.ndarray]:
    """Lattice AABBs (lo, hi) of keys as int64 arrays (small planets only)."""
    arr = np.array([tuple(k) for k in keys], dtype=np.int64).reshape(-1, 4)
    size = np.int64(CHUNK_CELLS) << arr[:, 0]
    lo = arr[:, 1:] * size[:, None]
    return lo, lo + size[:, None]


def overlap_matrix(a, b) -> np.ndarray:
    """Brute force: [i, j] is whether chunk a[i] and chunk b[j] share volume."""
    alo, ahi = boxes(a)
    blo, bhi = boxes(b)
    return np.all((alo[:, None, :] < bhi[None, :, :]) & (blo[None, :, :] < ahi[:, None, :]), axis=2)


@st.composite
def plan_pairs(draw):
    """A plan and its successor after a small move, a teleport or a settings change."""
    planet, lod, viewer = draw(scenes())
    edge = CHUNK_CELLS * planet.voxel_size
    kind = draw(st.sampled_from(["move", "teleport", "rings"]))
    lod2 = lod
    if kind == "move":
        step = draw(st.tuples(*[st.floats(-4, 4)] * 3))
        viewer2 = tuple(v + s * edge for v, s in zip(viewer, step))
    elif kind == "teleport":
        viewer2 = draw(viewers(planet))
    else:
        viewer2 = viewer
        lod2 = LodSettings(rings=draw(st.integers(1, 4)), max_levels=lod.max_levels)
    return planet, plan(viewer, planet, lod), plan(viewer2, planet, lod2), viewer2


@SETTINGS
@given(plan_pairs())
def test_diff_applies_and_is_nearest_first(pair):
    planet, prev, nxt, viewer = pair
    to_build, to_drop = diff(prev, nxt, viewer, planet)
    assert (prev - to_drop) | set(to_build) == nxt
    assert len(set(to_build)) == len(to_build) and not set(to_build) & prev
    assert to_drop == prev - nxt
    u = np.array(viewer) / planet.voxel_size

    def dist(k):
        lo, hi = (b[0].astype(float) for b in boxes([k]))
        return float(np.linalg.norm(np.maximum(np.maximum(lo - u, u - hi), 0.0)))

    d = [dist(k) for k in to_build]
    assert all(a <= b * (1 + 1e-12) + 1e-9 for a, b in zip(d, d[1:]))
    assert nearest_first(reversed(to_build), viewer, planet) == to_build  # order is input-independent


@SETTINGS
@given(plan_pairs(), st.randoms(use_true_random=False))
def test_streaming_with_droppable_never_opens_a_hole(pair, rnd):
    planet, prev, nxt, viewer = pair
    to_build, to_drop = diff(prev, nxt, viewer, planet)
    top = max((k[0] for k in prev | nxt), default=0)
    points = band_points(planet, 200, seed=len(prev))
    # Points where both plans have a chunk must stay covered throughout (elsewhere a cap or a teleport
    # legitimately changes what is covered).
    was_covered = (covering_counts(prev, points, top) > 0) & (covering_counts(nxt, points, top) > 0)
    nxt_list = sorted(nxt)
    # Replacement maps agree with brute-force geometric overlap.
    mapping = overlapping(to_drop, to_build)
    some = sorted(to_drop)[:40]
    if some and nxt_list:
        brute = overlap_matrix(some, nxt_list)
        for k, row in zip(some, brute):
            expected = frozenset(n for n, hit in zip(nxt_list, row) if hit)
            assert replacements(k, nxt) == expected == mapping[k]
    order = list(to_build)
    rnd.shuffle(order)  # the streamer may finish builds in any order
    ready = set(prev & nxt)
    displayed = set(prev)
    remaining = set(to_drop)
    batch = max(1, len(order) // 8)
    for i in range(0, len(order) + 1, batch):
        ready.update(order[i : i + batch])
        displayed.update(order[i : i + batch])
        gone = droppable(remaining, ready, nxt)
        assert gone <= remaining
        if gone and nxt_list:  # everything of the next plan overlapping a removed chunk is built
            hits = overlap_matrix(sorted(gone), nxt_list).any(axis=0)
            assert all(n in ready for n, hit in zip(nxt_list, hits) if hit)
        remaining -= gone
        displayed -= gone
        assert (covering_counts(displayed, points, top)[was_covered] > 0).all()
    assert not remaining and displayed == nxt


@SETTINGS
@given(plan_pairs(), st.randoms(use_true_random=False))
def test_drop_index_answers_as_droppable_while_chunks_arrive(pair, rnd):
    """The stream's incremental DropIndex frees exactly the leftovers droppable() frees, arrival by
    arrival, with some kept chunks rebuilt (leftovers that are pending themselves, as after a transition
    change)."""
    planet, prev, nxt, viewer = pair
    to_build, to_drop = diff(prev, nxt, viewer, planet)
    kept = sorted(prev & nxt)
    rebuilt = set(rnd.sample(kept, len(kept) // 3))
    pending = set(to_build) | rebuilt
    leftovers = set(to_drop) | rebuilt
    index = DropIndex()
    index.build(leftovers, pending)
    order = sorted(pending)
    rnd.shuffle(order)
    shown = set(leftovers)
    for key in [None, *order]:
        if key is not None:
            pending.discard(key)
            shown.discard(key)  # arrived: valid now, no longer a leftover
            index.arrived(key)
        freed = index.take_free()
        assert freed == droppable(shown, nxt - pending, nxt)
        shown -= freed
    assert not shown


def _filled(key, voxel_size) -> ChunkMesh:
    """A chunk mesh with one triangle, so its region changes when it comes or goes."""
    v = np.eye(3, dtype=np.float32)
    return ChunkMesh(key, voxel_size, v, v, np.arange(3, dtype=np.uint32).reshape(1, 3))


@SETTINGS
@given(plan_pairs(), st.randoms(use_true_random=False))
def test_a_stream_drops_as_droppable_in_batches_and_all_leftovers_once_complete(pair, rnd):
    """A live stream told of arrivals in batches (drop_ready after each) never keeps a leftover that
    droppable() frees nor drops one it does not; once the whole plan is in, the one-shot refresh's
    drop_leftovers leaves the same chunks and rewrites the same regions as drop_ready."""
    planet, prev, nxt, viewer = pair
    live, once = PlanetStream("live"), PlanetStream("once")
    for stream in (live, once):
        todo = stream.begin(prev, planet, viewer, False)
        stream.arrive([_filled(k, planet.voxel_size) for k in todo])
        stream.drop_leftovers()
        todo = stream.begin(nxt, planet, viewer, False)
    order = list(todo)
    rnd.shuffle(order)
    cut = sorted(rnd.sample(range(len(order) + 1), min(3, len(order) + 1)))
    for a, b in zip([0, *cut], [*cut, len(order)]):
        live.arrive([_filled(k, planet.voxel_size) for k in order[a:b]])
        live.drop_ready()
        leftovers = set(live.chunks) - live.valid
        assert not droppable(leftovers, live.valid, nxt)  # whatever may go went
    once.arrive([_filled(k, planet.voxel_size) for k in order])
    touched = once.drop_leftovers()
    assert set(once.chunks) == set(live.chunks) == set(nxt)
    assert touched == {region_of(k) for k in prev - nxt}


@SETTINGS
@given(plan_pairs())
def test_vectorised_overlap_pairs_are_the_pairs_found_one_at_a_time(pair):
    _, prev, nxt, _ = pair
    old, new = sorted(prev), sorted(nxt)
    i, j = overlap_index_pairs(key_array(old), key_array(new))
    assert len(i) == len(set(zip(i.tolist(), j.tolist())))  # each pair once
    assert sorted((old[a], new[b]) for a, b in zip(i.tolist(), j.tolist())) == sorted(
        (o, n) for o, n in overlap_pairs(set(old), set(new)))


def test_drop_index_beyond_the_packed_range_frees_as_droppable():
    """Chunk coordinates too large for the vectorised codes take the one-at-a-time path."""
    far = 1 << 21
    coarse = (1, far, 0, 0)
    fine = [(0, 2 * far + x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    assert overlap_index_pairs(key_array([coarse]), key_array(fine)) is None
    index = DropIndex()
    index.build({coarse, fine[0]}, fine)  # fine[0] is rebuilt: its own leftover
    assert index.take_free() == set()
    for key in fine[:-1]:
        index.arrived(key)
        assert index.take_free() == set()
    index.arrived(fine[-1])
    assert index.take_free() == {coarse}


def test_droppable_waits_for_all_finer_replacements():
    coarse = (1, 0, 0, 0)
    fine = [(0, x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    nxt = frozenset(fine[:5])  # three children culled: no surface there
    assert replacements(coarse, nxt) == nxt
    assert droppable({coarse}, set(fine[:4]), nxt) == frozenset()
    assert droppable({coarse}, set(fine[:5]), nxt) == {coarse}
    # Finer old chunks replaced by one coarser chunk wait for it, then all go at once.
    assert droppable(set(fine), set(), {coarse}) == frozenset()
    assert droppable(set(fine), {coarse}, {coarse}) == set(fine)
    # A chunk nothing replaces (e.g. now outside the frustum) goes at once.
    assert droppable({(0, 9, 9, 9)}, set(), nxt) == {(0, 9, 9, 9)}
    # A key present on both sides overlaps itself (a stale copy is never dropped before it is ready).
    assert overlapping({coarse}, {coarse}) == {coarse: frozenset({coarse})}
    assert droppable({coarse}, set(), {coarse}) == frozenset()


@SETTINGS
@given(st.lists(st.tuples(st.integers(0, 30), *[st.integers(-(2**40), 2**40)] * 3), max_size=40))
def test_key_array_holds_the_keys_exactly(rows):
    keys = [tuple(row) for row in rows]
    arr = key_array(iter(keys))  # any iterable, as a plan's frozenset
    assert arr.dtype == np.int64 and arr.shape == (len(keys), 4)
    assert arr.tolist() == [list(k) for k in keys]
