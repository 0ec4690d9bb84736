"""Ground detail: what the mesh cannot hold, drawn by the surface material near the camera.

Solid textures in planet space (the planet Empty's Object coordinates, in Blender units), so they are
fixed to the ground, never stretch on a cliff (no projection to stretch: the noise is 3D, which also
leaves out a triplanar blend's seams), cost no geometry and survive Convert to Mesh and its bakes:

- plants (grass, forest, tundra): patches of drier and darker growth, and tufted grain;
- sand (desert, beaches): wind ripples;
- rock (steep ground): strata in bands of height, and cracks;
- snow: a faint drift.

Each scale fades out where a pixel grows past a quarter of it (the view distance times a pixel's
angle, which a render sets from its camera and resolution), so nothing shimmers, and all of it where a
pixel grows past a quarter of a voxel (the mesh's own facets no longer show), so a planet seen from
orbit looks as it did. Sizes are shares of the planet's voxel: detail continues where the mesh stops,
on any planet.
"""

from __future__ import annotations

GROUND_DETAIL = "Ground Detail"  # the artist's amount, 0 (none) to 1 and past it
DEFAULT_GROUND_DETAIL = 1.0
# Radians a pixel spans: renders set it from their camera and resolution (scene/pixel_footprint.py);
# the viewport keeps the default, a 1920-pixel frame at Blender's 50 mm lens.
PIXEL_ANGLE, DEFAULT_PIXEL_ANGLE = "Pixel Angle", 1.0 / 1500.0
NEAR_VOXELS = (1.0 / 16.0, 0.25)  # pixel sizes (voxels) below which the detail is whole, above which gone
# Scales, in voxels: patches of growth, grain, ripples, strata and cracks.
PATCH, GRAIN, RIPPLE, STRATA, CRACK = 2.0, 0.08, 0.12, 0.35, 0.6
# How strongly each shows: colour (a share of the ground's own colour up or down, at one standard
# deviation of its noise) and bump height (a share of the scale).
PATCH_COLOR, GRAIN_COLOR, RIPPLE_COLOR, STRATA_COLOR, CRACK_COLOR, SNOW_COLOR = 0.25, 0.3, 0.12, 0.3, 0.5, 0.05
GRAIN_RELIEF, RIPPLE_RELIEF, STRATA_RELIEF, CRACK_DEPTH = 0.3, 0.15, 0.1, 0.2
NOISE_SD = 0.08  # Blender noise's standard deviation about 0.5 at a few octaves
DRY_TINT = (1.25, 1.1, 0.6, 1.0)  # sun-dried growth: yellower (a multiplier of the plant colour)


def ground_detail(nb, position, voxel_size: float, plants, sand, rock, snow):
    """(colour multiplier, bump height): sockets for the ground's base colour (multiplied) and its bump,
    from planet-space `position` and the biomes' shares at the point (sockets, 0-1)."""
    footprint = nb.math("MULTIPLY", nb.node("ShaderNodeCameraData").outputs["View Distance"],
                        nb.value(PIXEL_ANGLE, DEFAULT_PIXEL_ANGLE))
    # All of it only where a pixel is a small share of a voxel: where the mesh's facets would show.
    near = nb.map_range(footprint, NEAR_VOXELS[1] * voxel_size, NEAR_VOXELS[0] * voxel_size)
    amount = nb.math("MULTIPLY", nb.value(GROUND_DETAIL, DEFAULT_GROUND_DETAIL), near)

    def shown(voxels: float, share):
        """`share` (a socket) where a pixel is under a quarter of this scale, fading out by half of it."""
        size = voxels * voxel_size
        fade = nb.map_range(footprint, 0.5 * size, 0.25 * size)
        return nb.math("MULTIPLY", nb.math("MULTIPLY", fade, share), amount)

    def noise(voxels: float, detail: float, seed: float):
        return nb.noise(position, 1.0 / (voxels * voxel_size), detail, 0.55, w=seed)

    def centred(socket, gain: float):
        """A noise's swing about zero, `gain` at one standard deviation."""
        return nb.math("MULTIPLY", nb.math("SUBTRACT", socket, 0.5), gain / NOISE_SD)

    # Plants: patches (drier and darker), then grain.
    patches = noise(PATCH, 3.0, 11.0)
    dry = nb.math("MULTIPLY", nb.map_range(patches, 0.45, 0.65, smooth=True), shown(PATCH, plants))
    grain = noise(GRAIN, 2.0, 12.0)
    plant_shade = nb.math("ADD", centred(patches, PATCH_COLOR), centred(grain, GRAIN_COLOR))
    # Sand: ripples, distorted bands across planet space.
    ripples = nb.node("ShaderNodeTexWave", wave_type="BANDS", wave_profile="SIN")
    nb.feed(ripples.inputs["Vector"], position)
    ripples.inputs["Scale"].default_value = 1.0 / (RIPPLE * voxel_size)
    ripples.inputs["Distortion"].default_value = 6.0
    ripples.inputs["Detail"].default_value = 1.0
    ripple = ripples.outputs["Fac"]
    # Rock: strata in bands of height above the centre (level layers on any cliff), bent by noise, and
    # cracks (the distance to a Voronoi cell's edge).
    radius = nb.math("ADD", nb.vector_math("LENGTH", position), nb.math("MULTIPLY", noise(4.0, 2.0, 13.0),
                                                                          STRATA * 4.0 * voxel_size))
    strata = nb.math("SINE", nb.math("MULTIPLY", radius, 6.283185 / (STRATA * voxel_size)))
    cells = nb.node("ShaderNodeTexVoronoi", feature="DISTANCE_TO_EDGE")
    nb.feed(cells.inputs["Vector"], position)
    cells.inputs["Scale"].default_value = 1.0 / (CRACK * voxel_size)
    crack = nb.map_range(cells.outputs["Distance"], 0.06, 0.0, smooth=True)  # 1 in a crack
    rock_shade = nb.math("SUBTRACT", nb.math("MULTIPLY", strata, STRATA_COLOR),
                         nb.math("MULTIPLY", crack, CRACK_COLOR))

    shade = nb.math("MULTIPLY", plant_shade, shown(GRAIN, plants))
    swing = nb.math("MULTIPLY", nb.math("SUBTRACT", ripple, 0.5), 2.0)  # a sine's -1 to 1
    shade = nb.math("ADD", shade, nb.math("MULTIPLY", nb.math("MULTIPLY", swing, RIPPLE_COLOR), shown(RIPPLE, sand)))
    shade = nb.math("ADD", shade, nb.math("MULTIPLY", rock_shade, shown(STRATA, rock)))
    shade = nb.math("ADD", shade, nb.math("MULTIPLY", centred(grain, SNOW_COLOR), shown(GRAIN, snow)))
    tint = nb.node("ShaderNodeMix", data_type="RGBA")
    nb.feed(tint.inputs[0], dry)
    tint.inputs[6].default_value = (1.0, 1.0, 1.0, 1.0)
    tint.inputs[7].default_value = DRY_TINT
    multiplier = nb.node("ShaderNodeMix", data_type="RGBA", blend_type="MULTIPLY")
    multiplier.inputs[0].default_value = 1.0
    nb.feed(multiplier.inputs[6], tint.outputs[2])
    nb.feed(multiplier.inputs[7], nb.math("MAXIMUM", nb.math("ADD", shade, 1.0), 0.05))

    # Bump: each scale's height in Blender units, so a near crack is as deep as it looks.
    grown = nb.math("ADD", plants, snow)
    height = nb.math("MULTIPLY", centred(grain, GRAIN_RELIEF * GRAIN * voxel_size), shown(GRAIN, grown))
    height = nb.math("ADD", height, nb.math("MULTIPLY", nb.math("MULTIPLY", swing, RIPPLE_RELIEF * RIPPLE * voxel_size),
                                            shown(RIPPLE, sand)))
    rock_height = nb.math("SUBTRACT", nb.math("MULTIPLY", strata, STRATA_RELIEF * STRATA * voxel_size),
                          nb.math("MULTIPLY", crack, CRACK_DEPTH * CRACK * voxel_size))
    height = nb.math("ADD", height, nb.math("MULTIPLY", rock_height, shown(STRATA, rock)))
    return multiplier.outputs[2], height
