"""The planet's look in Blender: the height-gradient surface material and the ocean sphere."""
