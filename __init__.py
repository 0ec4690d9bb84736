"""Voxel Planets: GPU voxel planets with ring LOD for Blender.

The pure core (core/, lod/, gpu/) imports without bpy; the Blender glue is imported only by register().
"""


def register():
    from . import registration

    registration.register()


def unregister():
    from . import registration

    registration.unregister()
