"""Reactions to edits: settings changes mark a planet's built chunks stale."""

from __future__ import annotations

from .planet_state import state_for


def settings_changed(planet_obj) -> None:
    if planet_obj is not None and planet_obj.planet.uid:
        state_for(planet_obj.planet.uid).dirty = True
