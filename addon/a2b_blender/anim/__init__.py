"""Writing animation into Blender data: the one place that knows how Actions
store keys in each Blender version."""
