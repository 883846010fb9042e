"""Where the add-on's files are, in one place: the staged folder
(build/addon/a2b_blender/, or the installed add-on) holds the compiled `_a2b`,
the rigs and their bone maps, and the shipped models. No bpy here."""
import os

ADDON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RIGS_DIR = os.path.join(ADDON_DIR, "rigs")
MAPS_DIR = os.path.join(RIGS_DIR, "maps")
MODELS_DIR = os.path.join(ADDON_DIR, "models")


def rig_file(instrument):
    """The a2b rig of `instrument` ('piano' or 'violin')."""
    return os.path.join(RIGS_DIR, "pianist.json" if instrument == "piano" else "violinist.json")


def bone_map_file(kind):
    """The shipped bone map `kind` ('mixamo', 'rigify' …)."""
    return os.path.join(MAPS_DIR, f"{kind}.json")
