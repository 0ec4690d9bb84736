import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 1800.0
planet.voxel_size = 8.0
planet.seed = 99
planet.frequency = 0.0022222222222222222
planet.amplitude = 140.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.5
planet.min_height = 0.0
planet.continents = True
planet.continent_frequency = 0.0005555555555555556
planet.continent_threshold = -0.3
planet.ocean_depth = 40.0
planet.ridges = True
planet.ridge_height = 90.0
planet.warp = False
planet.terraces = False
planet.caves = False
planet.gradient = 'LAVA'
planet.ocean = True
planet.ocean_level = 3.0
planet.ocean_color = (0.9, 0.18, 0.02, 1.0)
planet.ocean_emission = 2.0
