"""Blender glue that turns chunk meshes into scene objects. Main thread only: bpy is not thread-safe."""
