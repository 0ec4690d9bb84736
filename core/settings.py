"""Frozen, validated planet settings.

Everything below the Blender glue works from these plain dataclasses. They are hashable, so a settings
hash keys caches and lets streaming discard results computed for stale settings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from .edits import NO_EDITS, Edits

MAX_OCTAVES = 16
# Voxel lattice coordinates run through int32 on the GPU; keep the planet (plus margin) well inside it.
MAX_LATTICE_EXTENT = 2**30
# Craters (TerrainLayers.craters): CRATER_FIELDS fields of cells, each CRATER_FINE times finer than the
# one before (so each finer one holds CRATER_FINE**2 times the craters per area). Every cell holds one
# crater, centred in the cell's middle half. It is cut along the local up into the ground under it where
# its centre lies within CRATER_SELECT[0] cells of that ground, fading out by CRATER_SELECT[1], so about
# sum(CRATER_SELECT) craters per cell of area reach the surface whatever the grid's orientation, each
# cut whole wherever the ground under it lies. Its profile reaches CRATER_REACH of its radius (at most
# CRATER_RADIUS cells) across, and the whole field fades out beyond its deepest bowl (plus CRATER_MARGIN
# cells) above or below the ground. A crater's support then stays within CRATER_SUPPORT cells of its
# centre, under the 0.75 that the 2x2x2 cells nearest a point can reach (a cell farther away has its
# centre at least 0.75 from the point), checked below with the deepest bowls allowed.
CRATER_FIELDS = 3
CRATER_FINE = 2.5
CRATER_RADIUS = 0.35
CRATER_REACH = 1.5
CRATER_SELECT = (0.2, 0.3)
CRATER_MARGIN = 0.05
CRATER_MAX_DEPTH = 0.5  # crater_depth at most: the bowl half as deep as the crater's radius
CRATER_SUPPORT = math.hypot(CRATER_RADIUS * CRATER_REACH,
                            CRATER_SELECT[1] + CRATER_MAX_DEPTH * CRATER_RADIUS + CRATER_MARGIN)
assert CRATER_SUPPORT <= 0.75 - 1e-3


def _check_finite(owner: str, name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ValueError(f"{owner}.{name} must be a finite number, got {value!r}")


def _check_int(owner: str, name: str, value: int, lo: int, hi: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool):
        raise ValueError(f"{owner}.{name} must be an integer, got {value!r}")
    if not lo <= value <= hi:
        raise ValueError(f"{owner}.{name} must be between {lo} and {hi}, got {value}")


@dataclass(frozen=True)
class NoiseSettings:
    """Seeded fBm of 3D simplex noise that lifts the sphere's surface (elevation >= 0)."""

    seed: int = 0
    frequency: float = 1.0 / 600.0  # cycles per Blender unit for the first octave
    amplitude: float = 40.0  # elevation in Blender units when the normalised fBm reaches 1
    octaves: int = 6
    lacunarity: float = 2.0
    persistence: float = 0.5
    min_height: float = 0.1  # flat plains: elevation = max(0, fbm - min_height), fbm in [0, 1]

    def __post_init__(self) -> None:
        _check_int("noise", "seed", self.seed, -(2**31), 2**31 - 1)
        _check_int("noise", "octaves", self.octaves, 1, MAX_OCTAVES)
        for name in ("frequency", "amplitude", "lacunarity", "persistence", "min_height"):
            _check_finite("noise", name, getattr(self, name))
        if self.frequency <= 0:
            raise ValueError(f"noise.frequency must be > 0, got {self.frequency}")
        if self.amplitude < 0:
            raise ValueError(f"noise.amplitude must be >= 0, got {self.amplitude}")
        if self.lacunarity < 1:
            raise ValueError(f"noise.lacunarity must be >= 1, got {self.lacunarity}")
        if not 0 < self.persistence <= 1:
            raise ValueError(f"noise.persistence must be in (0, 1], got {self.persistence}")
        if not 0 <= self.min_height < 1:
            raise ValueError(f"noise.min_height must be in [0, 1), got {self.min_height}")

    @property
    def elevation_bound(self) -> float:
        """Largest elevation the fBm can produce: the surface never rises above radius + this."""
        return self.amplitude * (1.0 - self.min_height)


@dataclass(frozen=True)
class TerrainLayers:
    """Density layers on top of the base fBm; each has its own toggle, seed and settings.

    Lengths are Blender units, frequencies cycles per unit. Ridges reuse the base octaves' noise values
    (ridged multifractal: sum of weighted (1 - |n|)^2), so they cost almost nothing.
    """

    continents: bool = True  # a low-frequency mask: land keeps the terrain, sea sinks to the ocean floor
    continent_seed: int = 11
    continent_frequency: float = 1.0 / 2800.0
    continent_threshold: float = 0.1  # -1..1: higher means less land
    ocean_depth: float = 20.0
    ridges: bool = True  # ridged multifractal mountains, added to the land
    ridge_height: float = 12.0
    warp: bool = False  # domain warping of the terrain noise: folds the surface into overhangs
    warp_seed: int = 23
    warp_frequency: float = 1.0 / 400.0
    warp_amplitude: float = 60.0
    terraces: bool = False  # flat steps with cliffs between them
    terrace_step: float = 30.0
    terrace_sharpness: float = 0.25  # (0, 1]: the fraction of each step that is cliff
    caves: bool = False  # 3D tunnels and caverns carved between two depths below the local surface
    cave_seed: int = 37
    cave_frequency: float = 1.0 / 90.0
    cave_thickness: float = 0.15  # (0, 1): tunnel width in noise units
    cave_depth_min: float = 15.0  # the crust above every cave is at least this thick
    cave_depth_max: float = 150.0
    erosion: bool = True  # eroded look without simulation: derivative-damped fBm, smooth valleys, sharp peaks
    erosion_strength: float = 2.0  # how strongly steep ground damps the finer octaves (slope damping)
    erosion_valleys: float = 1.0  # [0, 1]: how far the finer octaves fade out in the lowlands
    erosion_plains: float = 1.6  # land below this share of the fBm's reach flattens toward the shore: sediment
    erosion_peaks: float = 1.0  # [0, 1]: heights blended toward their square, so valleys widen and peaks sharpen
    craters: bool = False  # bowl-shaped impact craters with raised rims, at three scales
    crater_seed: int = 53
    crater_frequency: float = 1.0 / 500.0  # cells per unit of the largest craters' field (one crater per cell)
    crater_depth: float = 0.25  # bowl depth over crater radius, at most CRATER_MAX_DEPTH
    crater_rim: float = 0.3  # rim height over bowl depth, at most 1

    @classmethod
    def groups(cls) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """(toggle, its settings) per layer, in field order: each bool field opens a layer, and the
        fields after it, up to the next bool, are that layer's settings (the panel draws them so)."""
        groups: list[tuple[str, list[str]]] = []
        for f in fields(cls):
            if f.type in ("bool", bool):
                groups.append((f.name, []))
            else:
                groups[-1][1].append(f.name)
        return tuple((toggle, tuple(names)) for toggle, names in groups)

    @property
    def crater_reach(self) -> tuple[float, float]:
        """(highest rim, deepest bowl) the craters can add to the elevation, in Blender units: each field
        adds its own (overlapping craters of one field never add up), at its largest radius."""
        if not self.craters:
            return 0.0, 0.0
        radius = CRATER_RADIUS / self.crater_frequency * sum(CRATER_FINE**-k for k in range(CRATER_FIELDS))
        depth = self.crater_depth * radius
        return self.crater_rim * depth, depth

    def __post_init__(self) -> None:
        for name in ("continent_seed", "warp_seed", "cave_seed", "crater_seed"):
            _check_int("layers", name, getattr(self, name), -(2**31), 2**31 - 1)
        for name in ("continent_frequency", "continent_threshold", "ocean_depth", "ridge_height",
                     "warp_frequency", "warp_amplitude", "terrace_step", "terrace_sharpness", "cave_frequency",
                     "cave_thickness", "cave_depth_min", "cave_depth_max", "erosion_strength", "erosion_valleys",
                     "erosion_plains", "erosion_peaks", "crater_frequency", "crater_depth", "crater_rim"):
            _check_finite("layers", name, getattr(self, name))
        for name in ("continent_frequency", "warp_frequency", "cave_frequency", "terrace_step", "crater_frequency"):
            if getattr(self, name) <= 0:
                raise ValueError(f"layers.{name} must be > 0, got {getattr(self, name)}")
        for name in ("ocean_depth", "ridge_height", "warp_amplitude", "cave_depth_min", "erosion_strength",
                     "erosion_plains", "crater_depth", "crater_rim"):
            if getattr(self, name) < 0:
                raise ValueError(f"layers.{name} must be >= 0, got {getattr(self, name)}")
        if not -1 <= self.continent_threshold <= 1:
            raise ValueError(f"layers.continent_threshold must be in [-1, 1], got {self.continent_threshold}")
        if not 0 < self.terrace_sharpness <= 1:
            raise ValueError(f"layers.terrace_sharpness must be in (0, 1], got {self.terrace_sharpness}")
        if not 0 < self.cave_thickness < 1:
            raise ValueError(f"layers.cave_thickness must be in (0, 1), got {self.cave_thickness}")
        if not 0 <= self.erosion_peaks <= 1:
            raise ValueError(f"layers.erosion_peaks must be in [0, 1], got {self.erosion_peaks}")
        if self.crater_depth > CRATER_MAX_DEPTH:
            raise ValueError(f"layers.crater_depth must be <= {CRATER_MAX_DEPTH:g}, got {self.crater_depth}")
        if self.crater_rim > 1:
            raise ValueError(f"layers.crater_rim must be <= 1, got {self.crater_rim}")
        if not 0 <= self.erosion_valleys <= 1:
            raise ValueError(f"layers.erosion_valleys must be in [0, 1], got {self.erosion_valleys}")
        if self.cave_depth_max <= self.cave_depth_min:
            raise ValueError(f"layers.cave_depth_max {self.cave_depth_max:g} must exceed layers.cave_depth_min "
                             f"{self.cave_depth_min:g}")


@dataclass(frozen=True)
class PlanetSettings:
    """A planet centred on the origin of planet space. The defaults read as a planet from orbit: about
    1.8 % of the radius between the deepest sea floor and the highest peak, two thirds of it sea."""

    radius: float = 2000.0
    voxel_size: float = 8.0  # edge of one level-0 cell, Blender units
    noise: NoiseSettings = field(default_factory=NoiseSettings)
    layers: TerrainLayers = field(default_factory=TerrainLayers)
    edits: Edits = NO_EDITS  # sculpted raises, digs and flattens, applied in order after the terrain
    # Sliver-free meshing (gpu/reference_mc.py, lod/transitions.py); off: the plain mesher, for comparison.
    well_shaped_triangles: bool = True

    def __post_init__(self) -> None:
        _check_finite("planet", "radius", self.radius)
        _check_finite("planet", "voxel_size", self.voxel_size)
        if not isinstance(self.noise, NoiseSettings):
            raise ValueError(f"planet.noise must be NoiseSettings, got {type(self.noise).__name__}")
        if not isinstance(self.layers, TerrainLayers):
            raise ValueError(f"planet.layers must be TerrainLayers, got {type(self.layers).__name__}")
        if self.radius <= 0:
            raise ValueError(f"planet.radius must be > 0, got {self.radius}")
        if self.voxel_size <= 0:
            raise ValueError(f"planet.voxel_size must be > 0, got {self.voxel_size}")
        if not isinstance(self.edits, Edits):
            raise ValueError(f"planet.edits must be Edits, got {type(self.edits).__name__}")
        if not isinstance(self.well_shaped_triangles, bool):
            raise ValueError(f"planet.well_shaped_triangles must be True or False, got {self.well_shaped_triangles!r}")
        if self.edits.max_radius > self.radius:
            raise ValueError(f"Stamp radius {self.edits.max_radius:g} is beyond the planet: at most the "
                             f"planet's radius {self.radius:g}")
        limit = MAX_LATTICE_EXTENT // 2
        if self.radius / self.voxel_size > limit:
            raise ValueError(f"planet.voxel_size {self.voxel_size:g} is too small for radius {self.radius:g}: "
                             f"more than {limit} voxels from the centre")
        if self.outer_radius / self.voxel_size > limit:
            # The terrain, not the sphere, reaches too far: name the layer that lifts it most.
            layers = self.layers
            lifts = {"noise.amplitude": self.noise.elevation_bound,
                     "layers.ridge_height": layers.ridge_height if layers.ridges else 0.0,
                     "layers.terrace_step": layers.terrace_step if layers.terraces else 0.0,
                     "layers.crater_rim": layers.crater_reach[0]}
            name = max(lifts, key=lifts.get)
            raise ValueError(f"{name} is too large for radius {self.radius:g} at voxel size {self.voxel_size:g}: "
                             f"the terrain would reach more than {limit} voxels from the centre")
        for name, on in (("continent_frequency", self.layers.continents), ("warp_frequency", self.layers.warp),
                         ("cave_frequency", self.layers.caves)):
            if on and getattr(self.layers, name) * self.voxel_size >= 0.5:
                raise ValueError(f"layers.{name} {getattr(self.layers, name):g} is finer than two voxels "
                                 f"of {self.voxel_size:g}: it would only alias")
        finest = CRATER_FINE ** (CRATER_FIELDS - 1)
        if self.layers.craters and self.layers.crater_frequency * finest * self.voxel_size >= 0.5:
            raise ValueError(f"layers.crater_frequency {self.layers.crater_frequency:g} is too fine for voxels of "
                             f"{self.voxel_size:g}: the smallest craters' cells ({finest:g} times finer) would be "
                             f"under two voxels")

    @property
    def base(self) -> PlanetSettings:
        """These settings without the edits: what the terrain alone depends on."""
        if not len(self.edits):
            return self
        cached = self.__dict__.get("_base")
        if cached is None:
            cached = replace(self, edits=NO_EDITS)
            object.__setattr__(self, "_base", cached)
        return cached

    @property
    def land_bound(self) -> float:
        """Highest elevation any layer combination reaches above the radius."""
        layers = self.layers
        top = self.noise.elevation_bound + (layers.ridge_height if layers.ridges else 0.0) + layers.crater_reach[0]
        if layers.terraces:
            top = layers.terrace_step * math.ceil(top / layers.terrace_step)
        return top

    @property
    def outer_radius(self) -> float:
        """No surface lies farther from the centre than this."""
        return self.radius + self.land_bound

    @property
    def inner_radius(self) -> float:
        """No surface lies nearer the centre than this: the ocean floor, crater bowls, then the deepest caves."""
        layers = self.layers
        depth = (layers.ocean_depth if layers.continents else 0.0) + (layers.cave_depth_max if layers.caves else 0.0)
        return self.radius - depth - layers.crater_reach[1]


@dataclass(frozen=True)
class LodSettings:
    """Ring level of detail around the viewer."""

    rings: int = 8  # half-width of the level-0 cube, in level-0 chunks
    max_levels: int = 16
    hysteresis: float = 0.25  # fraction of a level-0 chunk the viewer may stray before a re-plan
    frustum_culling: bool = False
    transition_cells: bool = True  # Transvoxel cells where levels meet; off shows the cracks between them

    def __post_init__(self) -> None:
        _check_int("lod", "rings", self.rings, 1, 64)
        _check_int("lod", "max_levels", self.max_levels, 1, 32)
        _check_finite("lod", "hysteresis", self.hysteresis)
        if not 0 <= self.hysteresis < 0.5:
            raise ValueError(f"lod.hysteresis must be in [0, 0.5), got {self.hysteresis}")
