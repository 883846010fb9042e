"""Blender-free helpers of the add-on: importable and testable without bpy."""
