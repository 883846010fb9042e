"""Bone maps for a user's rig, as the animator makes them in the panel: a map
the core proposes from the rig's names (_a2b.propose_bone_map), corrected
row by row in Scene.a2b.bone_pairs, saved or loaded as bone-map JSON. The
matching itself is always the core's (_a2b.BoneMap)."""
import json
import os

from ..core import paths


class BoneMapError(ValueError):
    """A bone map that cannot be made or read, in one sentence."""


def rig_names(armature):
    """(bone names, parent names ('' for a root)) in the armature's order."""
    bones = armature.data.bones
    return [b.name for b in bones], [b.parent.name if b.parent is not None else "" for b in bones]


def propose(a2b, armature):
    names, parents = rig_names(armature)
    return a2b.propose_bone_map(names, parents, armature.name)


def fill_pairs(a2b, settings, bone_map):
    """The panel's rows from `bone_map`, one per a2b bone a map places."""
    settings.bone_pairs.clear()
    for name in a2b.mappable_bones():
        pair = settings.bone_pairs.add()
        pair.a2b_bone = name
        pair.target = bone_map.bones.get(name) or ""


def _edited_text(settings, target):
    bones = {pair.a2b_bone: pair.target or None for pair in settings.bone_pairs}
    return json.dumps({"format": "a2b-bone-map", "format_version": 1, "target": target, "bones": bones}, indent=1)


def edited(a2b, settings, target="edited"):
    """The panel's rows as the core's BoneMap (checked as a file would be)."""
    if len(settings.bone_pairs) == 0:
        raise BoneMapError("the edited bone map is empty: press Propose, or load a bone-map file")
    try:
        return a2b.parse_bone_map(_edited_text(settings, target), "the edited bone map")
    except a2b.InvalidInput as error:
        raise BoneMapError(str(error)) from None


def shipped(a2b, kind):
    try:
        return a2b.load_bone_map(paths.bone_map_file(kind))
    except a2b.InvalidInput as error:
        raise BoneMapError(str(error)) from None


def save(a2b, settings, path, target):
    """Writes the panel's map to `path` as bone-map JSON (temporary file, then rename)."""
    text = edited(a2b, settings, target).to_json()
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise BoneMapError(f"{path}: the folder does not exist")
    temporary = path + ".a2b-tmp"
    try:
        with open(temporary, "w") as out:
            out.write(text)
        os.replace(temporary, path)
    except OSError as error:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise BoneMapError(f"{path}: cannot write the bone map ({error.strerror})") from None


def load(a2b, settings, path):
    """Reads a bone-map JSON into the panel's rows."""
    try:
        bone_map = a2b.load_bone_map(path)
    except a2b.InvalidInput as error:
        raise BoneMapError(str(error)) from None
    fill_pairs(a2b, settings, bone_map)
    return bone_map


def for_bake(a2b, settings, armature):
    """The BoneMap a bake uses for settings.bone_map, or None for a2b's own names."""
    kind = settings.bone_map
    if kind == "a2b":
        return None
    if kind == "PROPOSED":
        return propose(a2b, armature)
    if kind == "EDITED":
        return edited(a2b, settings, armature.name)
    return shipped(a2b, kind)
