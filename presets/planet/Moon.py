import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 1700.0
planet.voxel_size = 8.0
planet.seed = 17
planet.frequency = 1 / 500
planet.amplitude = 30.0
planet.octaves = 6
planet.lacunarity = 2.1
planet.persistence = 0.5
planet.min_height = 0.0
planet.continents = False
planet.ridges = False
planet.warp = False
planet.terraces = False
planet.caves = False
planet.erosion = False
planet.craters = True
planet.crater_frequency = 1 / 700
planet.crater_depth = 0.3
planet.crater_rim = 0.3
planet.gradient = 'MOON'
planet.ocean = False
planet.ocean_level = 0.0
planet.ocean_color = (0.02, 0.1, 0.22, 1.0)
planet.ocean_emission = 0.0
planet.surface_style = 'GRADIENT'
planet.atmosphere = False
planet.clouds = False
planet.atmosphere_haze = 0.0
