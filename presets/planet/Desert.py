import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 1900.0
planet.voxel_size = 8.0
planet.seed = 77
planet.frequency = 1 / 700
planet.amplitude = 40.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.5
planet.min_height = 0.1
planet.continents = False
planet.ridges = False
planet.warp = True
planet.warp_frequency = 1 / 400
planet.warp_amplitude = 24.0
planet.terraces = True
planet.terrace_step = 8.0
planet.terrace_sharpness = 0.2
planet.caves = False
planet.ocean = False
planet.ocean_level = 0.0
planet.ocean_color = (0.02, 0.1, 0.22, 1.0)
planet.ocean_emission = 0.0
planet.gradient = 'DESERT'
planet.surface_style = 'GRADIENT'
planet.atmosphere = True
planet.atmosphere_style = 'AUTO'
planet.atmosphere_thickness = 0.03
planet.atmosphere_density = 0.2
planet.atmosphere_falloff = 0.3
planet.atmosphere_color = (0.9, 0.6, 0.45, 1.0)
planet.clouds = False
