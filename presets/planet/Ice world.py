import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 2200.0
planet.voxel_size = 8.0
planet.seed = 41
planet.frequency = 0.002
planet.amplitude = 130.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.45
planet.min_height = 0.2
planet.continents = False
planet.ridges = True
planet.ridge_height = 140.0
planet.warp = False
planet.terraces = False
planet.caves = False
planet.gradient = 'ICE'
planet.ocean = True
planet.ocean_level = 15.0
planet.ocean_color = (0.45, 0.65, 0.8, 1.0)
planet.ocean_emission = 0.0
