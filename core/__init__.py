"""Pure core shared by every layer: settings and chunk addressing. No bpy here."""
