import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 2000.0
planet.voxel_size = 8.0
planet.seed = 3
planet.frequency = 0.0016666666666666668
planet.amplitude = 160.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.5
planet.min_height = 0.05
planet.continents = True
planet.continent_frequency = 0.0004
planet.continent_threshold = 0.05
planet.ocean_depth = 60.0
planet.ridges = True
planet.ridge_height = 45.0
planet.warp = False
planet.terraces = False
planet.caves = True
planet.cave_frequency = 0.011111111111111112
planet.gradient = 'EARTH'
planet.ocean = True
planet.ocean_level = 2.0
planet.ocean_color = (0.02, 0.1, 0.22, 1.0)
planet.ocean_emission = 0.0
