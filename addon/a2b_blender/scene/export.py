"""Exporting a baked clip: FBX (baked animation, no leaf bones, deform bones
only, Unity and Unreal presets) and glTF (animations, sampled constraints),
passing only the options the running exporter has (they differ between
Blender versions: `export_animation_mode` is not in 3.4, for one)."""
import contextlib
import json
import os
import struct

import bpy
import numpy as np

from ..anim.keys import action_fcurves
from .props import prop_actions

FBX_PRESETS = {
    # Unity: Y up, −Z forward, metres as units (Unity's 1 unit = 1 m).
    "FBX_UNITY": dict(axis_forward="-Z", axis_up="Y", apply_unit_scale=True, apply_scale_options="FBX_SCALE_UNITS",
                      global_scale=1.0),
    # Unreal: Z up, −Y forward, centimetres (Unreal's 1 unit = 1 cm).
    "FBX_UNREAL": dict(axis_forward="-Y", axis_up="Z", apply_unit_scale=True, apply_scale_options="FBX_SCALE_NONE",
                       global_scale=100.0),
}

FBX_COMMON = dict(use_selection=True, object_types={"ARMATURE", "MESH"}, bake_anim=True, bake_anim_use_all_actions=False,
                  bake_anim_use_nla_strips=False, bake_anim_force_startend_keying=True, add_leaf_bones=False,
                  use_armature_deform_only=True, bake_anim_step=1.0, bake_anim_simplify_factor=0.0,
                  path_mode="AUTO")

GLTF_COMMON = dict(use_selection=True, export_animations=True, export_force_sampling=True, export_def_bones=False,
                   export_frame_range=True, export_animation_mode="ACTIVE_ACTIONS", export_bake_animation=True,
                   export_optimize_animation_size=False, export_yup=True, export_apply=False,
                   export_skins=True, export_current_frame=False, export_nla_strips=False)


def supported(operator, options):
    """The subset of `options` that this Blender's exporter accepts."""
    names = set(operator.get_rna_type().properties.keys())
    return {k: v for k, v in options.items() if k in names}


def select_performer(context, armature):
    for obj in context.view_layer.objects:
        obj.select_set(False)
    chosen = [armature] + [child for child in armature.children_recursive if child.type in {"MESH", "EMPTY"}]
    props = [o for o in context.scene.objects if "a2b_prop" in o and o not in chosen]
    for obj in chosen + props:
        obj.select_set(True)
    context.view_layer.objects.active = armature


@contextlib.contextmanager
def clip_at_time_zero(scene, actions):
    """Exporters write scene frame f at time f / fps; the clip must start at
    time 0 with its sound, so the actions (the armature's, the props') and
    the frame range are moved to start at frame 0 for the export, and moved
    back afterwards."""
    shift = scene.frame_start
    curves = [fcurve for action in actions for fcurve in action_fcurves(action)]

    def move(by):
        for fcurve in curves:
            for attribute in ("co", "handle_left", "handle_right"):
                values = np.empty(2 * len(fcurve.keyframe_points), np.float32)
                fcurve.keyframe_points.foreach_get(attribute, values)
                values[0::2] += by
                fcurve.keyframe_points.foreach_set(attribute, values)
            fcurve.update()

    start, end = scene.frame_start, scene.frame_end
    move(-shift)
    scene.frame_start, scene.frame_end = 0, end - shift
    try:
        yield
    finally:
        move(shift)
        scene.frame_start, scene.frame_end = start, end


@contextlib.contextmanager
def scene_named(scene, name):
    """The FBX exporter names its animation stack (the clip Unity and Unreal
    show) after the scene: the scene takes the take's name for the export."""
    before = scene.name
    scene.name = name
    try:
        yield
    finally:
        scene.name = before


def name_gltf_clips(path, name):
    """Names the animations of a written .glb or .gltf after the take (the
    exporter calls a merged clip "Animation")."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"glTF":  # .gltf: the JSON itself
        document = json.loads(data)
        for animation in document.get("animations", []):
            animation["name"] = name
        with open(path, "w") as f:
            json.dump(document, f)
        return
    (length,) = struct.unpack_from("<I", data, 12)
    document = json.loads(data[20:20 + length])
    for animation in document.get("animations", []):
        animation["name"] = name
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned, JSON padded with spaces
    rest = data[20 + length:]
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + len(rest)))
        f.write(struct.pack("<I4s", len(text), b"JSON") + text + rest)


def _write(fmt, filepath):
    if fmt.startswith("FBX"):
        op = bpy.ops.export_scene.fbx
        op(filepath=filepath, **supported(op, {**FBX_COMMON, **FBX_PRESETS[fmt]}))
    else:
        op = bpy.ops.export_scene.gltf
        options = {**GLTF_COMMON, "export_format": "GLB" if fmt == "GLB" else "GLTF_SEPARATE"}
        op(filepath=filepath, **supported(op, options))


def export_clip(context, armature, fmt, path):
    """Writes the clip of `armature` to `path` atomically, its first frame at
    time 0; returns the path."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{path}: folder '{folder}' does not exist")
    if os.path.isdir(path):  # refused before writing: a glTF's .bin would be replaced first
        raise ValueError(f"{path}: is a folder; choose a file name to export to")
    stem, ext = os.path.splitext(path)
    temp = f"{stem}.a2b-tmp{ext}"
    temp_bin, final_bin = f"{stem}.a2b-tmp.bin", f"{stem}.bin"
    select_performer(context, armature)
    action = armature.animation_data.action if armature.animation_data else None
    try:
        take = action.name if action is not None else context.scene.name
        actions = ([action] if action is not None else []) + prop_actions(armature)
        with clip_at_time_zero(context.scene, actions), scene_named(context.scene, take):
            _write(fmt, temp)
        if not fmt.startswith("FBX"):
            name_gltf_clips(temp, take)
        if fmt == "GLTF" and os.path.exists(temp_bin):  # the separate buffer is named after the file
            with open(temp) as f:
                text = f.read()
            with open(temp, "w") as f:
                f.write(text.replace(os.path.basename(temp_bin), os.path.basename(final_bin)))
            os.replace(temp_bin, final_bin)
        os.replace(temp, path)
    finally:
        for leftover in (temp, temp_bin):
            if os.path.exists(leftover):
                os.remove(leftover)
    return path
