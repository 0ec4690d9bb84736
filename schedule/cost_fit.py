"""A running fit of what a piece of main-thread work costs, so a live tick starts it only where it
should end before the tick's deadline. Pure Python (no bpy)."""

from __future__ import annotations


class CostFit:
    """Seconds = fixed_s + per_unit * units, the rate refitted after each timed run of at least
    min_units units (smaller runs are all fixed cost, noise for the rate). Starts from a slow
    machine's rate; quick to learn a slower rate (an overrun costs a tick), slow to trust a faster one."""

    def __init__(self, per_unit: float, fixed_s: float, min_units: int) -> None:
        self.per_unit, self.fixed_s, self.min_units = per_unit, fixed_s, min_units

    def estimate(self, units: int) -> float:
        return self.fixed_s + self.per_unit * units

    def observe(self, units: int, seconds: float) -> None:
        if units >= self.min_units:
            rate = max(0.0, seconds - self.fixed_s) / units
            self.per_unit += (0.5 if rate > self.per_unit else 0.1) * (rate - self.per_unit)
