"""What a planet stores in the .blend: its settings on the planet Empty (Object.planet)."""

from .planet import PlanetProperties, register_properties, unregister_properties

classes = (PlanetProperties,)

__all__ = ["PlanetProperties", "classes", "register_properties", "unregister_properties"]
