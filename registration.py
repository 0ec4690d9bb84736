"""Register and unregister everything Blender sees, in one place (imported only by register())."""

from __future__ import annotations

import bpy

from . import operators, panels, properties
from .gpu.api import stop_shared_workers
from .operators.add_planet import menu_func
from .operators.planet_presets import install_shipped_presets
from .streaming.handlers import register_handlers, unregister_handlers
from .streaming.stream import forget_all

_classes = (*properties.classes, *operators.classes, *panels.classes)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(_classes)


def register() -> None:
    _register_classes()
    properties.register_properties()
    bpy.types.VIEW3D_MT_add.append(menu_func)
    register_handlers()
    install_shipped_presets()


def unregister() -> None:
    unregister_handlers()  # and the live timer
    bpy.types.VIEW3D_MT_add.remove(menu_func)
    stop_shared_workers()  # joins the GPU thread and releases its GL objects
    forget_all()
    properties.unregister_properties()
    _unregister_classes()  # reverse order of registration
