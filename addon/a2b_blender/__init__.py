"""a2b for Blender: bake performances of piano and violin from audio.

This is the add-on's shell. The native core `_a2b` sits beside this file in
the staged folder (build/addon/a2b_blender/); when it is missing or was built
for another Python, the add-on still registers and says why in words.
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


def register():
    # Nothing to register yet but the check of the native module; operators
    # and panels arrive with the add-on issue.
    native.load()


def unregister():
    pass
