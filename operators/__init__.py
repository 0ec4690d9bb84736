"""One operator per file; thin: each calls plain functions from scene/ and schedule/."""

from .add_planet import PLANET_OT_add
from .bake_planet import PLANET_OT_bake
from .clear_planet import PLANET_OT_clear
from .live_toggle import PLANET_OT_live_toggle
from .planet_presets import PLANET_MT_presets, PLANET_OT_preset_add
from .refresh_planet import PLANET_OT_refresh
from .restore_planet import PLANET_OT_restore

classes = (PLANET_OT_add, PLANET_OT_refresh, PLANET_OT_clear, PLANET_OT_live_toggle, PLANET_MT_presets,
           PLANET_OT_preset_add, PLANET_OT_bake, PLANET_OT_restore)
