"""Clouds: a thin shell just above the highest terrain, its cover drawn from seeded noise on the
sphere. Opaque where the noise clears a threshold picked for the Coverage setting, transparent
elsewhere, so in Cycles the clouds cast their shadows on the ground with no extra work."""

from __future__ import annotations

from statistics import NormalDist

from . import shells
from .node_builder import NodeBuilder, set_if_changed
from .surface import new_material

THRESHOLD, SEED, SCALE, OPACITY = "Threshold", "Seed", "Scale", "Opacity"
NOISE_DETAIL, NOISE_ROUGHNESS, NOISE_DISTORTION = 8.0, 0.62, 0.5
# Blender's noise at the detail and roughness above is close to normal about its mean: the threshold
# for a coverage is a quantile of it (measured over the sphere by benchmarks/looks.py).
NOISE_MEAN, NOISE_SD = 0.5, 0.06
DEFAULTS = {"coverage": 0.35, "height": 0.004, "scale": 4.0, "opacity": 0.95}  # a new planet's clouds
EDGE_SOFTNESS = 0.08  # noise units from clear sky to full cloud: thin edges, dense cores
# Seen from below (the shell's back faces) a cloud is lit through: a share of its light is translucent
# (the sun's light carried to the far side), less in the thick cores, which are dark-based as real ones
# are; from above it is the diffuse white it always was, and it shades the ground as before (light
# reaching its top is not let through). CORE_SPAN: noise units past the threshold to a full core.
TRANSLUCENCY, CORE_DARKENING, CORE_SPAN = 0.3, 0.7, 0.12
# Relief on the deck's underside, from the same noise: lumpy bases, not a sheet (bump strength).
DECK_RELIEF = 0.6


def coverage_threshold(coverage: float) -> float:
    """The noise value above which a share `coverage` of the sphere is cloud."""
    coverage = min(max(coverage, 1e-4), 1.0 - 1e-4)
    return NormalDist(NOISE_MEAN, NOISE_SD).inv_cdf(1.0 - coverage)


def update_clouds(planet_obj) -> None:
    props = planet_obj.planet
    if not props.clouds:
        shells.remove_shell(planet_obj, "clouds_object")
        return
    mat = clouds_material(planet_obj)
    try:
        top = props.to_settings()[0].outer_radius - props.radius
    except ValueError:
        top = 0.0  # the panel shows the error; the clouds keep to the radius until it is fixed
    shells.ensure_shell(planet_obj, "clouds_object", "Clouds", mat,
                        props.radius + max(top, 0.0) + props.cloud_height * props.radius)


def clouds_material(planet_obj):
    props = planet_obj.planet
    mat = props.clouds_material
    if mat is None:
        mat = new_material(planet_obj, "clouds", "Clouds")
        _build(mat.node_tree)
    nodes = mat.node_tree.nodes
    set_if_changed(nodes[THRESHOLD].outputs[0], coverage_threshold(props.cloud_coverage))
    set_if_changed(nodes[SEED].outputs[0], (props.cloud_seed % 10007) * 1.618)
    set_if_changed(nodes[SCALE].outputs[0], props.cloud_scale)
    set_if_changed(nodes[OPACITY].outputs[0], props.cloud_opacity)
    return mat


def _build(tree) -> None:
    nb = NodeBuilder(tree)
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Base Color"].default_value = (0.9, 0.9, 0.9, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
    coords = nb.node("ShaderNodeTexCoord")
    direction = nb.vector_math("NORMALIZE", coords.outputs["Object"])  # the shell's own sphere
    noise = nb.noise(direction, nb.value(SCALE, 4.0), NOISE_DETAIL, NOISE_ROUGHNESS, w=nb.value(SEED, 0.0))
    noise.node.inputs["Distortion"].default_value = NOISE_DISTORTION  # swirls rather than blobs
    threshold = nb.value(THRESHOLD, 0.5)
    cover = nb.map_range(noise, nb.math("SUBTRACT", threshold, EDGE_SOFTNESS / 2),
                         nb.math("ADD", threshold, EDGE_SOFTNESS / 2), smooth=True)
    core = nb.map_range(noise, threshold, nb.math("ADD", threshold, CORE_SPAN), smooth=True)
    below = nb.node("ShaderNodeNewGeometry").outputs["Backfacing"]  # the shell seen from inside
    bump = nb.node("ShaderNodeBump")
    nb.feed(bump.inputs["Strength"], nb.math("MULTIPLY", below, DECK_RELIEF))
    nb.feed(bump.inputs["Height"], core)
    nb.feed(bsdf.inputs["Normal"], bump.outputs["Normal"])
    translucent = nb.node("ShaderNodeBsdfTranslucent")
    translucent.inputs["Color"].default_value = bsdf.inputs["Base Color"].default_value
    nb.feed(translucent.inputs["Normal"], bump.outputs["Normal"])
    lit_through = nb.node("ShaderNodeMixShader", "Lit Through")
    thinness = nb.math("SUBTRACT", 1.0, nb.math("MULTIPLY", core, CORE_DARKENING))
    nb.feed(lit_through.inputs[0], nb.math("MULTIPLY", nb.math("MULTIPLY", thinness, TRANSLUCENCY), below))
    nb.feed(lit_through.inputs[1], bsdf.outputs[0])
    nb.feed(lit_through.inputs[2], translucent.outputs[0])
    mix = nb.node("ShaderNodeMixShader")
    nb.feed(mix.inputs[0], nb.math("MULTIPLY", cover, nb.value(OPACITY, 0.95), name="Cloud Mask"))
    nb.feed(mix.inputs[1], nb.node("ShaderNodeBsdfTransparent").outputs[0])
    nb.feed(mix.inputs[2], lit_through.outputs[0])
    nb.feed(output.inputs["Surface"], mix.outputs[0])
