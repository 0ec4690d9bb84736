"""The viewer's motion as a planet's stream sees it, frame to frame: its last position and last step,
from which the look-ahead extrapolates where it heads. Pure Python (no bpy)."""

from __future__ import annotations

from collections.abc import Sequence

Viewer = tuple[float, float, float]


class ViewerMotion:
    def __init__(self) -> None:
        self.last_viewer: Viewer | None = None
        self.last_step: Viewer | None = None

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
