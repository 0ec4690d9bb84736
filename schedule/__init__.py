"""What to build and show, frame by frame, pure Python (no bpy): per-planet stream state, the
look-ahead that prepares the next plans, and the heap settle that keeps the cycle collector quiet."""
