"""The look-ahead's decisions (schedule/lookahead.py) as pure functions, without Blender: the viewer
path extrapolation, merging close switches, the work lists and their quota, the hold decision, and the
plan cache."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import PLAIN_LAYERS
from voxel_planets.core.chunks import CHUNK_CELLS, ChunkKey
from voxel_planets.core.regions import group_by_region, region_of
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings
from voxel_planets.gpu.mesh import ChunkMesh
from voxel_planets.lod import nearest_first, plan, snap_step, transition_masks
from voxel_planets.schedule.lookahead import (
    GRACE_CHUNKS,
    HORIZON_STEPS,
    MAX_STEP_CHUNKS,
    MERGE_FRAMES,
    Lookahead,
    extrapolate,
    hold_decision,
    hold_limit,
    inside,
    merge_close_switches,
)
from voxel_planets.schedule.store import MeshStore, PlanCache
from voxel_planets.schedule.stream import FINISH_LIMIT_S, PlanetStream
from voxel_planets.schedule.work_lists import (
    MAX_QUOTA,
    frame_quota,
    frames_to,
    plan_items,
    region_by_region,
    work_lists,
)

PLANET = PlanetSettings(layers=PLAIN_LAYERS, radius=300.0, voxel_size=8.0,
                        noise=NoiseSettings(frequency=1 / 2000, amplitude=600.0, min_height=0.0))
LOD = LodSettings(rings=2)
EDGE = CHUNK_CELLS * PLANET.voxel_size  # a level-0 chunk, in Blender units


def motion_of(*viewers):
    """The motion Lookahead.step reports after these viewers, in turn."""
    ahead, motion = Lookahead(), None
    for viewer in viewers:
        motion = ahead.step(viewer)
    return motion


def distance(a, b) -> float:
    return math.dist(a, b)


@pytest.fixture(scope="module")
def plans():
    """Distinct real plans of the small planet, from viewers moving along x above its surface."""
    return [plan((x, 0.0, 330.0), PLANET, LOD) for x in (0.0, 300.0, 600.0, 900.0)]


# -- extrapolate ------------------------------------------------------------------------------------

def test_a_steady_orbit_is_followed_along_its_curve():
    radius, angle = 400.0, 0.04  # 16 units a step, well under a jump
    circle = [(radius * math.cos(angle * k), radius * math.sin(angle * k), 330.0) for k in range(-2, 13)]
    motion = motion_of(*circle[:3])
    path = extrapolate(circle[2], motion, PLANET)
    assert len(path) == HORIZON_STEPS
    velocity, turn = motion
    assert path[0] == pytest.approx(tuple(p + v + a for p, v, a in zip(circle[2], velocity, turn)))
    assert path[1] == pytest.approx(tuple(p + 2 * v + 3 * a for p, v, a in zip(circle[2], velocity, turn)))
    tangent = [tuple(p + k * v for p, v in zip(circle[2], velocity)) for k in range(1, 11)]
    for k in range(1, 11):  # second order: much closer to the orbit than its tangent
        true = circle[2 + k]
        assert distance(path[k - 1], true) < 0.2 * distance(tangent[k - 1], true)
    assert distance(path[9], circle[12]) < 8.0 and distance(tangent[9], circle[12]) > 30.0  # ten steps on


def test_a_jerk_is_extrapolated_to_first_order():
    viewer = (100.0, 0.0, 330.0)
    step, turn = (10.0, 0.0, 0.0), (0.0, 3.0, 0.0)  # the step changed by over a quarter of itself
    path = extrapolate(viewer, (step, turn), PLANET)
    assert path == [(100.0 + 10.0 * k, 0.0, 330.0) for k in range(1, HORIZON_STEPS + 1)]
    gentle = extrapolate(viewer, (step, (0.0, 2.0, 0.0)), PLANET)  # a quarter at most: a steady turn
    assert gentle[0] == (110.0, 2.0, 330.0) and gentle[1] == (120.0, 6.0, 330.0)


def test_a_jump_or_a_viewer_standing_still_gives_no_forecast():
    viewer, zero = (0.0, 0.0, 330.0), (0.0, 0.0, 0.0)
    longest = MAX_STEP_CHUNKS * EDGE
    assert extrapolate(viewer, ((0.0, 1.01 * longest, 0.0), zero), PLANET) is None
    assert extrapolate(viewer, ((0.0, 0.99 * longest, 0.0), zero), PLANET) is not None
    assert extrapolate(viewer, (zero, zero), PLANET) is None
    assert extrapolate(viewer, None, PLANET) is None
    assert motion_of(viewer) is None  # one viewer: no step yet
    assert motion_of(viewer, (3.0, 0.0, 330.0)) == ((3.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert motion_of(viewer, (3.0, 0.0, 330.0), (7.0, 1.0, 330.0)) == ((4.0, 1.0, 0.0), (1.0, 1.0, 0.0))


# -- merge_close_switches ----------------------------------------------------------------------------

def along_x(per_step: float):
    """A forecast viewer path from the origin along x."""
    return [(per_step * k, 0.0, 0.0) for k in range(1, HORIZON_STEPS + 1)]


def test_two_close_switches_merge_only_within_the_hold_limit(plans):
    first, second = plans[0], plans[1]
    limit = hold_limit(LOD)
    slow = along_x(0.1 * EDGE)  # at step 6 the viewer is 0.6 chunks out: inside the hold limit
    switches = [(3, first), (6, second)]
    kept, merged = merge_close_switches(switches, slow, (0, 0, 0), PLANET, LOD)
    assert kept == [(6, second)] and len(merged) == 1 and merged[0] is first
    assert switches == [(3, first), (6, second)]  # the input is left as it was
    fast = along_x((limit + 0.1) / 6 * EDGE)  # at step 6 just past the hold limit: both stay
    assert not inside(fast[5], (0, 0, 0), PLANET, limit)
    assert merge_close_switches(switches, fast, (0, 0, 0), PLANET, LOD) == ([(3, first), (6, second)], ())
    reach = [(3, first), (3 + MERGE_FRAMES, second)]  # as far apart as merging reaches
    assert merge_close_switches(reach, slow, (0, 0, 0), PLANET, LOD)[0] == [(3 + MERGE_FRAMES, second)]
    apart = [(3, first), (4 + MERGE_FRAMES, second)]
    assert merge_close_switches(apart, slow, (0, 0, 0), PLANET, LOD) == (apart, ())


def test_a_chain_of_three_close_switches_keeps_both_plans_merged_away(plans):
    first, second, third = plans[:3]
    kept, merged = merge_close_switches([(2, first), (5, second), (8, third)], along_x(0.05 * EDGE),
                                        (0, 0, 0), PLANET, LOD)
    assert kept == [(8, third)]
    assert len(merged) == 2 and merged[0] is first and merged[1] is second
    # Merged into a later switch than the first, a plan is not one the shown plan switches to next.
    later = [(2, first), (20, second), (24, third)]
    assert merge_close_switches(later, along_x(0.05 * EDGE), (0, 0, 0), PLANET, LOD) == (
        [(2, first), (24, third)], ())


# -- hold_limit and hold_decision ------------------------------------------------------------------

def test_the_hold_limit_stays_inside_the_level_0_cube():
    for rings in range(1, 17):
        lod = LodSettings(rings=rings)
        margin = snap_step(rings) / 2 + lod.hysteresis
        limit = hold_limit(lod)
        assert limit >= margin  # never less than the planner's own margin
        assert limit <= max(margin, rings)  # inside the level-0 cube (half-width: rings) where the margin is
        assert limit == min(margin + GRACE_CHUNKS, rings) or limit == margin
    assert hold_limit(LodSettings(rings=12)) == 2 + 0.25 + GRACE_CHUNKS  # room for the whole grace
    assert hold_limit(LOD) == 2.0  # rings 2: the cube's face, not the grace


def test_a_switch_is_held_only_while_it_waits_for_work_within_the_grace():
    centre = (0, 0, 0)
    viewer = (1.3 * EDGE, 0.0, 0.0)  # just past the planner's margin (1.25 chunks at 2 rings)
    last = (1.2 * EDGE, 0.0, 0.0)

    def held(merged=False, next_plan=True, ready=False, at=viewer, before=last):
        return hold_decision(merged, next_plan, ready, at, before, centre, PLANET, LOD)

    assert held()  # the next forecast plan, not ready: wait
    assert not held(ready=True)
    assert not held(next_plan=False)  # a plan the look-ahead did not prepare: no reason to wait
    assert held(merged=True, next_plan=False, ready=True)  # merged into the next: wait for that one
    assert held(before=None)  # the first frame: no extrapolation
    far = (2.1 * EDGE, 0.0, 0.0)  # past the hold limit (2 chunks at 2 rings)
    assert not held(at=far, before=(2.0 * EDGE, 0.0, 0.0))
    assert not held(merged=True, next_plan=False, at=far, before=(2.0 * EDGE, 0.0, 0.0))
    # Held on, the next frame's viewer (3.1 chunks out) would be past this plan's snapping cell.
    assert not held(before=(1.3 * EDGE - 1.8 * EDGE, 0.0, 0.0))


# -- work lists and quota ------------------------------------------------------------------------------

def test_region_by_region_groups_keys_by_region_in_first_seen_order():
    keys = [(0, 5, 0, 0), (0, 0, 0, 0), (0, 6, 1, 0), (1, 0, 0, 0),
            (0, 1, 2, 3), (0, 4, 3, 3), (1, 2, 1, 0), (0, 9, 0, 0)]
    out = region_by_region(keys)
    assert out == [(0, 5, 0, 0), (0, 6, 1, 0), (0, 4, 3, 3),  # region (0, 1, 0, 0)
                   (0, 0, 0, 0), (0, 1, 2, 3),  # region (0, 0, 0, 0)
                   (1, 0, 0, 0), (1, 2, 1, 0),  # region (1, 0, 0, 0)
                   (0, 9, 0, 0)]  # region (0, 2, 0, 0)
    # Sorted keys come out as core.regions.group_by_region groups them: key order within each region.
    grouped = group_by_region(keys)
    assert region_by_region(sorted(keys)) == [k for group in grouped.values() for k in group]
    assert list(grouped) == list(dict.fromkeys(region_of(k) for k in sorted(keys)))


def test_group_by_region_groups_as_the_sorted_keys_do(plans):
    """group_by_region groups without sorting the whole plan: the same dict, in the same order, as
    grouping the sorted keys one by one, also for negative coordinates and several levels."""
    rng = np.random.default_rng(11)
    scattered = {(int(lv), *map(int, xyz)) for lv, *xyz in rng.integers(-40, 40, size=(3000, 4)) if lv >= 0}
    for keys in (*plans, frozenset(scattered)):
        expected: dict = {}
        for key in sorted(keys):
            expected.setdefault(region_of(key), []).append(key)
        grouped = group_by_region(keys)
        assert grouped == expected and list(grouped) == list(expected)


def test_a_plan_lists_its_new_chunks_then_its_rebuilt_ones_region_by_region(plans):
    shown, target = plans[0], plans[1]
    viewer = (300.0, 0.0, 330.0)
    masks = transition_masks(target)
    rebuilt_keys = sorted(target & shown)[:3]
    items = plan_items(target, shown, viewer, PLANET, masks, rebuilt_keys)
    keys = [k for k, _ in items]
    assert keys == region_by_region(nearest_first(target - shown, viewer, PLANET) + tuple(rebuilt_keys))
    assert set(keys) == (target - shown) | set(rebuilt_keys) and all(m == masks[k] for k, m in items)


def test_the_work_lists_leave_out_what_is_made_or_listed_before(plans):
    first, second = (plan_items(p, plans[0], (0.0, 0.0, 330.0), PLANET, dict.fromkeys(p, 0), ())
                     for p in plans[1:3])
    store = MeshStore()
    store.reset_for(PLANET)
    stored, flying = first[0], first[1]
    store.meshes[stored] = object()
    orders = work_lists([first, second], store, frozenset({flying}))
    assert orders[0] == first[2:]
    assert orders[1] == [item for item in second if item not in first]
    assert len(orders[1]) < len(second)  # the two plans share chunks: made once, for the first


def _mesh(key: ChunkKey, triangles: int, mask: int = 0) -> ChunkMesh:
    """A chunk mesh of `triangles` triangles (0: an empty chunk) with transition mask `mask`."""
    if not triangles:
        return ChunkMesh.empty(key, PLANET.voxel_size, mask)
    positions = np.zeros((3, 3), np.float32)
    return ChunkMesh(key, PLANET.voxel_size, positions, positions.copy(), np.zeros((triangles, 3), np.uint32), mask)


def test_the_store_keeps_meshes_shown_before_for_a_plan_that_needs_them_again(plans):
    """Meshes the stream stops showing wait among the recent ones: a later switch takes them and the
    work lists leave them out, so nothing is made twice while they last; oldest out first past either
    bound, and none kept across a change of settings."""
    a, b, c, d, e = ((0, x, 0, 2) for x in range(5))
    store = MeshStore(recent_chunks=3, recent_triangles=100)
    store.reset_for(PLANET)
    other = PlanetSettings(layers=PLAIN_LAYERS, radius=310.0, voxel_size=8.0)
    store.remember([_mesh(e, 10)], other)  # made with other settings: not kept
    shown_a, shown_b = _mesh(a, 10, mask=1), _mesh(b, 0, mask=2)
    piece_a = SimpleNamespace(source=shown_a)  # its region piece comes back with it
    store.remember([shown_a, shown_b], PLANET, [piece_a, SimpleNamespace(source=shown_a)])
    assert not store.has(a, 1) and len(store.recent) == 2  # not stored: a forecast's lists recall them
    found, missing = store.take([a, b, c], {a: 1, b: 5, c: 0})
    assert found == [shown_a, shown_b] and missing == [c]  # an empty chunk serves every mask
    assert store.recalled == 2 and not store.recent and not store.recent_pieces
    assert store.pieces == {a: piece_a}  # another mesh's piece is not b's
    store.remember([shown_a], PLANET)
    assert store.take([a], {a: 3}) == ([], [a])  # another mask: other transition cells, made anew
    # Recalled into the store by the work lists: not listed, and then at hand for the switch.
    orders = work_lists([[(a, 1), (c, 0)]], store, frozenset())
    assert orders == [[(c, 0)]] and store.has(a, 1) and store.meshes[(a, 1)] is shown_a
    # What the forecast no longer needs is forgotten: only meshes shown before are kept.
    store.keep_only(set())
    assert not store.has(a, 1) and not store.recent
    # Bounds: three meshes at most, 100 triangles at most; the oldest go first.
    store.remember([shown_a], PLANET)
    store.remember([_mesh(b, 30), _mesh(c, 30)], PLANET)
    assert list(store.recent) == [(a, 1), (b, 0), (c, 0)]
    store.remember([_mesh(d, 0)], PLANET)
    assert list(store.recent) == [(b, 0), (c, 0), (d, -1)]
    store.remember([_mesh(e, 50)], PLANET)
    assert list(store.recent) == [(c, 0), (d, -1), (e, 0)]  # 110 triangles with b's 30
    store.reset_for(other)
    assert not store.recent and store.take([c], {c: 0}) == ([], [c])


def test_the_quota_spreads_the_work_evenly_up_to_each_switch(plans):
    items = [(k, 0) for k in sorted(plans[1])]
    assert frame_quota([(5, plans[1])], [items[:20]]) == 4  # 20 chunks over 5 frames
    assert frame_quota([(6, plans[1])], [items[:20]]) == 4  # rounded up: ready in time
    # The second plan's own work is spread up to its switch, behind the first plan's.
    assert frame_quota([(4, plans[1]), (10, plans[2])], [items[:8], items[8:30]]) == 3
    assert frame_quota([(4, plans[1]), (10, plans[2])], [items[:20], items[20:30]]) == 5
    assert frame_quota([(1, plans[1])], [items[:100]]) == MAX_QUOTA  # capped, however close the switch
    assert frame_quota([(0, plans[1])], [items[:3]]) == 3 and frames_to(0) == 1
    assert frame_quota([], []) == 0


def test_a_forecast_of_a_moving_viewer_plans_the_switches_ahead():
    stream = PlanetStream("units")
    viewers = [(20.0 * k, 0.0, 330.0) for k in range(3)]
    stream.begin(stream.planner.update(viewers[0], PLANET, LOD), PLANET, viewers[0])
    ahead = Lookahead()
    for viewer in viewers:
        motion = ahead.step(viewer)
    ahead.forecast(stream, viewers[-1], motion, PLANET, LOD)
    path = extrapolate(viewers[-1], motion, PLANET)
    expected, _ = merge_close_switches(stream.planner.forecast(path, PLANET, LOD, limit=3), path,
                                       stream.planner.centre, PLANET, LOD)
    assert ahead.switches and ahead.switches == expected[:2]
    index, first = ahead.switches[0]
    # Nothing is generated yet: the first plan's list is all its chunks not shown, region by region.
    masks = ahead.masks_for(first, True)
    assert ahead._orders[0] == plan_items(first, stream.plan, path[index - 1], PLANET, masks, ())
    assert ahead._quota == frame_quota(ahead.switches, ahead._orders) > 0
    assert masks is ahead.masks_for(first, True)  # computed once per plan object


# -- PlanCache ---------------------------------------------------------------------------------------

def test_the_plan_cache_makes_each_value_once_per_plan_object(plans):
    cache, made = PlanCache(size=2), []

    def make(name):
        return lambda: made.append(name) or name

    shown = plans[0]
    assert cache.get("a", (plans[1], shown), make("a1")) == "a1"
    assert cache.get("a", (plans[1], shown), make("again")) == "a1"  # the same plans: not made again
    assert cache.get("a", (frozenset(list(plans[1])), shown), make("a1 copy")) == "a1 copy"  # equal, not the same
    assert cache.get("b", (plans[1], shown), make("b1")) == "b1"  # something else of the same plans
    assert made == ["a1", "a1 copy", "b1"]
    assert cache.get("c", (plans[2],), make("c")) == "c" and len(cache.entries) == 1  # past its size: cleared
    assert cache.get("a", (plans[1], shown), make("a1 remade")) == "a1 remade"
    cache.entries[("d", id(plans[3]))] = ((plans[2],), "stale")  # as if the id had been reused
    assert cache.get("d", (plans[3],), make("d")) == "d"


# -- PlanetStream.finishing ------------------------------------------------------------------------

def arrive_all(stream, keys):
    """Every key arrives as an empty chunk mesh."""
    none = np.zeros((0, 3), np.float32)
    return stream.arrive([ChunkMesh(k, PLANET.voxel_size, none, none, none.astype(np.uint32)) for k in keys])


def test_a_switch_under_way_is_shown_before_the_next_begins_unless_the_settings_changed():
    """Live mode lets the switch under way show complete (generated and written) before a new plan
    replaces it, so a camera that keeps moving while the planet is behind still sees whole plans."""
    stream = PlanetStream("units")
    here, near = (0.0, 0.0, 330.0), (2 * EDGE, 0.0, 330.0)
    arrive_all(stream, stream.begin(plan(here, PLANET, LOD), PLANET, here))
    assert stream.complete and not stream.finishing(PLANET, True)  # nothing under way
    todo = stream.begin(plan(near, PLANET, LOD), PLANET, near)
    assert todo and stream.pending == set(todo)
    assert stream.finishing(PLANET, True)  # only the viewer moved: this switch shows first
    other = PlanetSettings(layers=PLAIN_LAYERS, radius=300.0, voxel_size=8.0,
                           noise=NoiseSettings(seed=3, frequency=1 / 2000, amplitude=600.0, min_height=0.0))
    assert not stream.finishing(other, True)  # new settings show at once
    assert not stream.finishing(PLANET, False)  # so does switching transition cells
    stream.error = "the generator failed"
    assert not stream.finishing(PLANET, True)  # a failed job is not waited for
    stream.error = None
    assert not stream.finishing(PLANET, True, now=stream.began_at + FINISH_LIMIT_S)  # stuck: give way
    arrive_all(stream, todo)
    stream.touched = {"a region still to write"}
    assert not stream.pending and stream.finishing(PLANET, True)  # generated, not yet written
    stream.touched = set()  # written
    assert not stream.complete and stream.finishing(PLANET, True)  # the old plan's leftovers still show
    stream.drop_ready()  # they go (empty: no region to rewrite)
    assert stream.complete and not stream.finishing(PLANET, True)  # shown: the next plan begins


def test_a_timed_tick_builds_the_drop_index_only_where_it_fits_and_within_a_few_ticks(monkeypatch):
    """The index of which leftovers may go is built in a live tick only where its learned cost ends
    before the tick's deadline; the leftovers stay shown meanwhile, and begin to go at the latest after
    MAX_BUILD_WAITS ticks however busy they are. A tick past its deadline removes a few and leaves the
    rest to the next."""
    import time

    from voxel_planets.schedule import drops
    from voxel_planets.schedule import stream as stream_module

    per_check = 8  # removals between looks at the clock: a few, for this small planet's 34 leftovers
    monkeypatch.setattr(stream_module, "REMOVALS_BETWEEN_CHECKS", per_check)

    def switched():
        stream = PlanetStream("drops")
        here, near = (0.0, 0.0, 330.0), (2 * EDGE, 0.0, 330.0)
        arrive_all(stream, stream.begin(plan(here, PLANET, LOD), PLANET, here))
        arrive_all(stream, stream.begin(plan(near, PLANET, LOD), PLANET, near))
        assert not stream.complete  # generated; the old plan's leftovers still show
        return stream

    past, ahead = time.perf_counter() - 1.0, lambda: time.perf_counter() + 1.0
    busy = switched()
    for _ in range(drops.MAX_BUILD_WAITS):
        busy.drop_ready(past)  # no time left: put off
        assert not busy.drops.built and not busy.complete
    leftovers = len(busy.chunks) - len(busy.valid)
    assert leftovers > 2 * per_check
    busy.drop_ready(past)  # waited long enough: built however busy the tick; some leftovers go
    assert busy.drops.built and len(busy.chunks) - len(busy.valid) == leftovers - per_check
    calls = 1
    while not busy.complete:  # the rest on later ticks, as many each as go between looks at the clock
        busy.drop_ready(past)
        calls += 1
    assert calls == -(-leftovers // per_check)
    quiet = switched()
    quiet.drop_ready(ahead())  # the tick that began the plan leaves it to the next
    assert not quiet.drops.built
    quiet.drop_ready(ahead())
    assert quiet.drops.built and quiet.complete
    untimed = switched()
    untimed.drop_ready()  # a synchronous refresh builds at once
    assert untimed.complete
    # The fit learns a slower rate at once and trusts a faster one slowly.
    cost = drops.BuildCost(seconds_per_chunk=1e-6, fixed_s=0.0)
    cost.observe(1000, 0.004)
    assert cost.per_chunk == pytest.approx(2.5e-6)
    cost.observe(1000, 0.0)
    assert cost.per_chunk == pytest.approx(2.25e-6)
    cost.observe(10, 1.0)  # too small a build to say anything about the rate
    assert cost.per_chunk == pytest.approx(2.25e-6) and cost.estimate(2000) == pytest.approx(4.5e-3)
