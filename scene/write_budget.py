"""A live tick's region writes within its main-thread budget: a running fit of what a write costs
(WriteCost, learned from these writes), the rule for which write goes this tick and which waits for
the next (WriteBudget), and the writes themselves (write_regions_within). A one-shot refresh writes
everything (scene_writer.write_regions) and needs none of it."""

from __future__ import annotations

import time

from ..schedule.cost_fit import CostFit
from .scene_writer import RegionWrite

# A call's first write may end this long after the deadline: a tick spent mostly on a new plan still
# shows a region (and ends soon after its budget), while one that would end later waits a tick.
FIRST_WRITE_GRACE_S = 0.004


class WriteCost(CostFit):
    """Main-thread seconds a region write takes, from its triangles (a CostFit), so a tick starts a
    write only when it should end before the tick's deadline."""

    def __init__(self, seconds_per_triangle: float = 4e-7, fixed_s: float = 3e-4) -> None:
        super().__init__(seconds_per_triangle, fixed_s, min_units=1000)

    @property
    def per_triangle(self) -> float:
        return self.per_unit


write_cost = WriteCost()


class WriteBudget:
    """One timed call's region writes: which go before `deadline` (a perf_counter time); what each
    one cost goes to the fit."""

    def __init__(self, deadline: float) -> None:
        self.deadline = deadline

    def waits(self, stream, keys, written: int) -> bool:
        """Whether the write of a region showing `keys` waits for a later call: the first of a call
        goes where its estimated cost ends it within FIRST_WRITE_GRACE_S of the deadline (else the
        next call's first goes whatever the time, so no region waits longer), a further one only where
        it ends before the deadline."""
        if not written and stream.writes_waited:
            return False
        end = time.perf_counter() + write_cost.estimate(sum(stream.chunks[k].triangle_count for k in keys))
        return end > self.deadline + (0.0 if written else FIRST_WRITE_GRACE_S)

    def wrote(self, triangles: int, seconds: float) -> None:
        write_cost.observe(triangles, seconds)


def write_regions_within(planet_obj, stream, touched: set, deadline: float) -> set:
    """Rewrite the touched regions (all of them after a reset) that fit before `deadline`; returns
    the ones left for a later call."""
    if not touched and not stream.rewrite_all:
        return set()
    write, budget = RegionWrite(planet_obj, stream, touched, all_now=False), WriteBudget(deadline)
    left, written = set(), 0
    for region in write.order:
        if region not in write.staged and budget.waits(stream, stream.by_region[region], written):
            left.add(region)
            continue
        written += 1
        filled = write.write(region)
        if filled is not None:
            budget.wrote(*filled)
    write.finish(left, written)
    return left
