import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 1900.0
planet.voxel_size = 8.0
planet.seed = 77
planet.frequency = 0.0014285714285714286
planet.amplitude = 150.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.5
planet.min_height = 0.1
planet.continents = False
planet.ridges = False
planet.warp = True
planet.warp_frequency = 0.0025
planet.warp_amplitude = 60.0
planet.terraces = True
planet.terrace_step = 22.0
planet.terrace_sharpness = 0.2
planet.caves = False
planet.gradient = 'DESERT'
planet.ocean = False
planet.ocean_level = 0.0
planet.ocean_color = (0.02, 0.1, 0.22, 1.0)
planet.ocean_emission = 0.0
