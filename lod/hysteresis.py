"""Stateful wrapper around plan() that ignores small viewer moves, so the plan does not thrash when the
viewer hovers over a chunk border."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterable, Sequence

from ..core.chunks import ChunkKey
from ..core.settings import LodSettings, PlanetSettings
from .cubes import chunk_edge, snap_centre, snap_step
from .planner import Plane, chunk_arrays, cull_frustum, keys_from_arrays


class Planner:
    """Remembers the level-0 cube it planned for and re-plans only past the hysteresis margin.

    Let e be half a snapping step of level-0 chunks (cubes.snap_step: one chunk edge, 16 * voxel_size,
    below WIDE_SNAP_RINGS rings, two from there) and h = lod.hysteresis * chunk edge. `update` keeps the
    current plan while the viewer is in the cube centre's snapping cell (within e on every axis, where
    plan() would agree) or within e + h of the centre on every axis. Otherwise, or when planet/lod
    settings differ from the last call, it re-plans for snap_centre(viewer), which is within e of the
    viewer on every axis. Hence:

      * after a re-plan at viewer position q (`anchor`), every viewer position within distance h of q
        (per axis, so also in Euclidean distance) gets the very same plan object back;
      * a viewer oscillating across a border by less than h changes the plan at most once;
      * the viewer is always within e + h of the level-0 cube centre per axis, i.e. at least
        rings - e / edge - hysteresis chunks inside the level-0 cube.

    The frustum (when lod.frustum_culling is on) is re-applied whenever it changes; it does not move the
    anchor. `version` increments on every change of the returned plan.

    Plans are kept for the last few cube centres (PLANS_KEPT), so a plan that forecast() made is the very
    object update() returns on reaching it, and plans share their ChunkKey objects (keys_from_arrays).
    """

    PLANS_KEPT = 4

    def __init__(self) -> None:
        self.planet: PlanetSettings | None = None
        self.lod: LodSettings | None = None
        self.centre: tuple[int, int, int] | None = None  # level-0 cube centre, level-0 chunk units
        self.anchor: tuple[float, float, float] | None = None  # viewer position at the last re-plan
        self.plan: frozenset[ChunkKey] = frozenset()
        self.version = 0
        self._chunks = None  # per-level arrays of the un-frustum-culled plan
        self._unculled_plan: frozenset[ChunkKey] = frozenset()  # and that plan
        self._frustum: tuple | None = None
        self._known: dict = {}  # {key: key} of the current plan: new plans reuse its key objects
        self._plans: OrderedDict = OrderedDict()  # (planet, lod, centre) -> (arrays, plan), most recent last

    def _unculled(self, centre, planet: PlanetSettings, lod: LodSettings):
        """(chunk arrays, plan) for a cube centre without frustum culling, from the cache when kept."""
        key = (planet, lod, centre)
        entry = self._plans.get(key)
        if entry is None:
            chunks = chunk_arrays(centre, planet, lod)
            entry = self._plans[key] = (chunks, keys_from_arrays(chunks, self._known))
            while len(self._plans) > self.PLANS_KEPT:
                self._plans.popitem(last=False)
        else:
            self._plans.move_to_end(key)
        return entry

    def _needs_replan(self, viewer: Sequence[float], planet: PlanetSettings, lod: LodSettings) -> bool:
        if self.centre is None or planet != self.planet or lod != self.lod:
            return True
        return _leaves(self.centre, viewer, planet, lod)

    def forecast(self, viewers: Iterable[Sequence[float]], planet: PlanetSettings, lod: LodSettings,
                 limit: int | None = None) -> list[tuple[int, frozenset[ChunkKey]]]:
        """The plans update() would switch to if called with `viewers` in turn, without changing this
        planner: [(1-based index of the viewer that switches, plan)], in order, at most `limit` of them.
        Empty before the first update, for other settings, or with frustum culling (the future frustum
        is unknown). Each plan is the object update() will return there (see PLANS_KEPT).
        """
        if self.centre is None or planet != self.planet or lod != self.lod or lod.frustum_culling:
            return []
        centre, shown, switches = self.centre, self.plan, []
        for index, viewer in enumerate(viewers, 1):
            if limit is not None and len(switches) >= limit:
                break
            if not _leaves(centre, viewer, planet, lod):
                continue
            new_centre = snap_centre(viewer, planet, lod.rings)
            if new_centre != centre:
                centre = new_centre
                plan = self._unculled(centre, planet, lod)[1]
                if plan != shown:  # a move that leaves the plan as it was switches nothing (update())
                    shown = plan
                    switches.append((index, plan))
        return switches

    def update(
        self,
        viewer: Sequence[float],
        planet: PlanetSettings,
        lod: LodSettings,
        frustum: Iterable[Plane] | None = None,
    ) -> frozenset[ChunkKey]:
        """The plan for this viewer; the same object as last time unless something had to change."""
        frustum_key = None
        if lod.frustum_culling and frustum is not None:
            frustum_key = tuple(tuple(float(v) for v in p) for p in frustum)
        changed = False
        if self._needs_replan(viewer, planet, lod):
            centre = snap_centre(viewer, planet, lod.rings)
            if centre != self.centre or planet != self.planet or lod != self.lod:
                self._chunks, self._unculled_plan = self._unculled(centre, planet, lod)
                self.centre, self.planet, self.lod = centre, planet, lod
                changed = True
            self.anchor = tuple(float(v) for v in viewer)
        if changed or frustum_key != self._frustum:
            if frustum_key is None:
                new = self._unculled_plan
            else:
                new = keys_from_arrays(cull_frustum(self._chunks, frustum_key, planet.voxel_size), self._known)
            self._frustum = frustum_key
            if new != self.plan:
                self.plan = new
                self._known = {k: k for k in new}
                self.version += 1
        return self.plan


def _leaves(centre: tuple[int, int, int], viewer: Sequence[float], planet: PlanetSettings, lod: LodSettings) -> bool:
    """Whether a viewer is past the hysteresis margin of the cube centred at `centre`."""
    if snap_centre(viewer, planet, lod.rings) == centre:
        return False  # still in the snapping cell: plan() itself would give this plan
    if lod.hysteresis == 0.0:
        return True  # keep exactly plan()'s behaviour, without float comparisons at the border
    edge = chunk_edge(planet)
    limit = replan_margin(lod)
    return any(abs(float(v) / edge - c) >= limit for v, c in zip(viewer, centre))


def replan_margin(lod: LodSettings) -> float:
    """How far (level-0 chunks, per axis) from its cube's centre the viewer may go before a re-plan:
    half the snapping step, plus the hysteresis."""
    return snap_step(lod.rings) / 2 + lod.hysteresis
