"""The planet's look as a whole, above its parts: the shells (ocean, atmosphere, clouds) and the values
the surface material derives from the settings, brought in step in one call wherever the look's
settings change."""

from __future__ import annotations

from . import atmosphere, clouds, ocean, surface


def update_look(planet_obj) -> None:
    """Bring every shell, and the values the surface derives, in step with the planet's settings; make
    the surface material if the planet has none (a new planet, or one whose material was deleted)."""
    surface.surface_material(planet_obj)
    ocean.update_ocean(planet_obj)
    atmosphere.update_atmosphere(planet_obj)
    clouds.update_clouds(planet_obj)
    surface.sync_surface(planet_obj)
