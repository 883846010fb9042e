"""Building and changing Blender data: performers, bakes, sound strips."""
