"""What a planet stores in the .blend (its settings on the planet Empty, Object.planet, and its sculpt
edits inside them), the sculpt brush's settings (Scene.planet_brush) and the add-on's preferences."""

from .edits import PlanetBrushSettings
from .planet import PlanetProperties, register_properties, unregister_properties
from .preferences import VoxelPlanetsPreferences

classes = (PlanetBrushSettings, PlanetProperties, VoxelPlanetsPreferences)

__all__ = ["PlanetBrushSettings", "PlanetProperties", "VoxelPlanetsPreferences", "classes", "register_properties",
           "unregister_properties"]
