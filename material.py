"""The planet material: the vertex `height` attribute through a colour ramp into a Principled BSDF.

Editing the ramp recolours the planet without regenerating any geometry.
"""

from __future__ import annotations

import bpy

MATERIAL_NAME = "Voxel Planet"
GRADIENT = (  # position, RGBA: sea-level plains read as shallow seas, then beach, lowland, highland, rock, snow
    (0.000, (0.015, 0.06, 0.20, 1.0)),
    (0.015, (0.55, 0.50, 0.34, 1.0)),
    (0.06, (0.10, 0.26, 0.05, 1.0)),
    (0.40, (0.24, 0.26, 0.10, 1.0)),
    (0.65, (0.30, 0.25, 0.21, 1.0)),
    (0.88, (0.92, 0.92, 0.95, 1.0)),
)


def planet_material() -> bpy.types.Material:
    mat = bpy.data.materials.get(MATERIAL_NAME)
    if mat is not None:
        return mat
    mat = bpy.data.materials.new(MATERIAL_NAME)
    if not mat.use_nodes:  # always on from Blender 5.0; needed on 4.2-4.5
        mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Roughness"].default_value = 0.85
    attr = nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "height"
    attr.location = (-700, 300)
    ramp = nodes.new("ShaderNodeValToRGB")
    ramp.name = ramp.label = "Height Gradient"
    ramp.location = (-450, 300)
    elements = ramp.color_ramp.elements
    while len(elements) < len(GRADIENT):
        elements.new(0.5)
    for element, (pos, colour) in zip(elements, GRADIENT):
        element.position, element.color = pos, colour
    links.new(attr.outputs["Fac"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    return mat
