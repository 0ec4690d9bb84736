"""Voxel Planets: GPU voxel planets with ring LOD for Blender.

The pure layers (core/, lod/, gpu/, bake/, schedule/) import without bpy; the Blender glue
(properties/, operators/, panels/, scene/, material/) is imported only here, when Blender registers
the extension. docs/architecture.md describes the layers.
"""


def _classes():
    from . import operators, panels, properties

    return (*properties.classes, *operators.classes, *panels.classes)


def register():
    import bpy

    from . import properties
    from .operators.add_planet import menu_func
    from .operators.planet_presets import install_shipped_presets
    from .properties.preferences import apply, preferences
    from .scene.handlers import register_handlers

    for cls in _classes():
        bpy.utils.register_class(cls)
    properties.register_properties()
    prefs = preferences()
    if prefs is not None:
        apply(prefs)
    bpy.types.VIEW3D_MT_add.append(menu_func)
    register_handlers()
    install_shipped_presets()


def unregister():
    import bpy

    from . import properties
    from .gpu.api import stop_shared_workers
    from .operators.add_planet import menu_func
    from .scene.handlers import unregister_handlers
    from .schedule.stream import forget_all

    unregister_handlers()  # and the live timer
    bpy.types.VIEW3D_MT_add.remove(menu_func)
    stop_shared_workers()  # joins the GPU thread and releases its GL objects
    forget_all()
    properties.unregister_properties()
    for cls in reversed(_classes()):
        bpy.utils.unregister_class(cls)
