"""A small vocabulary for building shader node trees in code: each call adds one node, links the
sockets it is given (a number sets the input's value instead) and returns the output socket, so a
material reads as the formula it computes."""

from __future__ import annotations

import math

import bpy

# Materials and worlds always have node trees from Blender 5.0 on (`use_nodes` is deprecated there,
# to go in 6.0); before, a new one has none until `use_nodes` is set.
NODES_ALWAYS_ON = bpy.app.version >= (5, 0, 0)


def with_nodes(data):
    """A new Material or World, with its node tree made where Blender does not make one by itself."""
    if not NODES_ALWAYS_ON and not data.use_nodes:
        data.use_nodes = True
    return data


def set_if_changed(socket, value) -> None:
    """Set a socket's value only when it differs: every write is a depsgraph update (and a redraw)."""
    current = socket.default_value
    pairs = zip(current, value) if hasattr(current, "__len__") else ((current, value),)
    if not all(math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9) for a, b in pairs):  # sockets hold float32
        socket.default_value = value


class NodeBuilder:
    def __init__(self, tree, frame=None):
        self.tree = tree
        self.frame = frame  # new nodes go into this frame, so the editor groups them
        self.column = 0

    def node(self, kind: str, name: str | None = None, **props):
        node = self.tree.nodes.new(kind)
        if name is not None:
            node.name = node.label = name
        for key, value in props.items():
            setattr(node, key, value)
        if self.frame is not None:
            node.parent = self.frame
        self.column += 1
        node.location = (-1800 + 160 * (self.column % 12), -200 * (self.column // 12))
        return node

    def feed(self, socket, value) -> None:
        """Link a socket to an output, or set its value."""
        if value is None:
            return
        if hasattr(value, "is_output"):
            self.tree.links.new(value, socket)
        else:
            socket.default_value = value

    def math(self, operation: str, a, b=None, c=None, name: str | None = None, clamp: bool = False):
        node = self.node("ShaderNodeMath", name, operation=operation, use_clamp=clamp)
        for socket, value in zip(node.inputs, (a, b, c)):
            self.feed(socket, value)
        return node.outputs[0]

    def vector_math(self, operation: str, a, b=None, name: str | None = None):
        node = self.node("ShaderNodeVectorMath", name, operation=operation)
        self.feed(node.inputs[0], a)
        self.feed(node.inputs[1], b)
        return node.outputs["Value" if operation in ("LENGTH", "DOT_PRODUCT", "DISTANCE") else "Vector"]

    def map_range(self, value, from_min, from_max, to_min=0.0, to_max=1.0, name: str | None = None,
                  smooth: bool = False):
        """Value mapped to [to_min, to_max], clamped; smooth: a smoothstep between the ends."""
        node = self.node("ShaderNodeMapRange", name, interpolation_type="SMOOTHSTEP" if smooth else "LINEAR")
        for key, v in (("Value", value), ("From Min", from_min), ("From Max", from_max), ("To Min", to_min),
                       ("To Max", to_max)):
            self.feed(node.inputs[key], v)
        return node.outputs["Result"]

    def mix_color(self, factor, a, b, name: str | None = None):
        node = self.node("ShaderNodeMix", name, data_type="RGBA")
        self.feed(node.inputs[0], factor)
        self.feed(node.inputs[6], a)
        self.feed(node.inputs[7], b)
        return node.outputs[2]

    def color(self, name: str, rgba):
        """An RGB node the panel edits: a named color constant."""
        node = self.node("ShaderNodeRGB", name)
        node.outputs[0].default_value = tuple(rgba)
        return node.outputs[0]

    def value(self, name: str, default: float):
        """A Value node the panel or the planet's settings edit: a named constant."""
        node = self.node("ShaderNodeValue", name)
        node.outputs[0].default_value = default
        return node.outputs[0]

    def noise(self, vector, scale, detail: float, roughness: float = 0.5, w=None, name: str | None = None):
        """Blender's fBm noise (Fac in about [0, 1]); with w, 4D noise (w picks an independent field)."""
        node = self.node("ShaderNodeTexNoise", name, noise_dimensions="4D" if w is not None else "3D")
        self.feed(node.inputs["Vector"], vector)
        self.feed(node.inputs["Scale"], scale)
        self.feed(node.inputs["Detail"], detail)
        self.feed(node.inputs["Roughness"], roughness)
        if w is not None:
            self.feed(node.inputs["W"], w)
        return node.outputs["Fac"]

    def attribute(self, name: str):
        node = self.node("ShaderNodeAttribute")
        node.attribute_name = name
        return node.outputs["Fac"]
