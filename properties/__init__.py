"""What a planet stores in the .blend (its settings on the planet Empty, Object.planet), and the
add-on's preferences."""

from .planet import PlanetProperties, register_properties, unregister_properties
from .preferences import VoxelPlanetsPreferences

classes = (PlanetProperties, VoxelPlanetsPreferences)

__all__ = ["PlanetProperties", "VoxelPlanetsPreferences", "classes", "register_properties",
           "unregister_properties"]
