import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 1800.0
planet.voxel_size = 8.0
planet.seed = 99
planet.frequency = 1 / 450
planet.amplitude = 30.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.5
planet.min_height = 0.0
planet.continents = True
planet.continent_frequency = 1 / 1800
planet.continent_threshold = -0.2
planet.ocean_depth = 14.0
planet.ridges = True
planet.ridge_height = 24.0
planet.warp = False
planet.terraces = False
planet.caves = False
planet.ocean = True
planet.ocean_level = 3.0
planet.ocean_color = (0.9, 0.18, 0.02, 1.0)
planet.ocean_emission = 3.0
planet.gradient = 'LAVA'
planet.surface_style = 'GRADIENT'
planet.atmosphere = True
planet.atmosphere_style = 'AUTO'
planet.atmosphere_thickness = 0.025
planet.atmosphere_density = 0.4
planet.atmosphere_falloff = 0.4
planet.atmosphere_haze = 0.0
planet.atmosphere_color = (1.0, 0.45, 0.25, 1.0)
planet.clouds = False
