"""a2b for Blender: bake performances of piano and violin from audio.

The sidebar tab "a2b" of the 3D Viewport adds a performer (a2b.add_performer),
bakes a recording onto it (a2b.bake_performance) and exports the clip
(a2b.export_clip); settings live on Scene.a2b. The native core `_a2b`, the
rigs and the models sit beside this file in the staged folder
(build/addon/a2b_blender/); when the core is missing or was built for another
Python, the add-on still registers and its panel says why in words.
"""

bl_info = {
    "name": "a2b: Audio to Body Dynamics",
    "author": "a2b developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > a2b",
    "description": "Bake a piano or violin performance from an audio recording",
    "category": "Animation",
}

from .core import native  # noqa: E402  (bl_info must come first for Blender)

try:  # the Blender classes; absent when imported outside Blender (plain pytest of core/)
    import bpy
    from . import operators, panels, properties
except ImportError:
    bpy = None

_MODULES = ("properties", "operators", "panels")


def register():
    native.load()  # a missing or foreign _a2b is reported in the panel, not raised
    for name in _MODULES:
        for cls in globals()[name].CLASSES:
            bpy.utils.register_class(cls)
    properties.register_properties()


def unregister():
    properties.unregister_properties()
    for name in reversed(_MODULES):
        for cls in reversed(globals()[name].CLASSES):
            bpy.utils.unregister_class(cls)
