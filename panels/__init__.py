"""Sidebar panels (3D viewport, tab "Planet")."""

from .planet_panel import VIEW3D_PT_planet, VIEW3D_PT_planet_layers, VIEW3D_PT_planet_lod, VIEW3D_PT_planet_noise

classes = (VIEW3D_PT_planet, VIEW3D_PT_planet_noise, VIEW3D_PT_planet_layers, VIEW3D_PT_planet_lod)
