"""The planet's panels: 3D viewport sidebar (tab "Planet") and the object's properties."""

from .planet_panel import OBJECT_PANELS, VIEW3D_PANELS, VIEW3D_PT_planet_add

classes = (VIEW3D_PT_planet_add, *VIEW3D_PANELS, *OBJECT_PANELS)
