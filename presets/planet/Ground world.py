import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

# A world for the fall from orbit to the ground: a 200 km radius (a 1.8 km horizon at 8 m, where the
# default planet's is 180 m), relief in metres, and a one-metre voxel at the camera.
planet.radius = 200000.0
planet.voxel_size = 1.0
planet.seed = 3
planet.frequency = 1 / 100000
planet.amplitude = 1500.0
planet.octaves = 10
planet.lacunarity = 2.0
planet.persistence = 0.5
planet.min_height = 0.1
planet.continents = True
planet.continent_frequency = 1 / 250000
planet.continent_threshold = 0.1
planet.ocean_depth = 800.0
planet.ridges = True
planet.ridge_height = 300.0
planet.warp = False
planet.terraces = False
planet.caves = False
planet.craters = False
planet.erosion = True
planet.ocean = True
planet.ocean_level = 75.0
planet.ocean_color = (0.02, 0.1, 0.22, 1.0)
planet.ocean_emission = 0.0
planet.gradient = 'EARTH'
planet.surface_style = 'BIOMES'
planet.atmosphere = True
planet.atmosphere_style = 'AUTO'
planet.atmosphere_thickness = 0.045
planet.atmosphere_density = 1.4
planet.atmosphere_falloff = 0.3
planet.atmosphere_haze = 0.0
planet.atmosphere_color = (0.175, 0.41, 1.0, 1.0)
planet.clouds = True
planet.cloud_coverage = 0.35
planet.cloud_seed = 3
planet.rings = 4
planet.render_rings = 4
