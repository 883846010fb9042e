"""Exporting a baked clip: FBX (baked animation, no leaf bones, deform bones
only, Unity and Unreal presets) and glTF (animations, sampled constraints),
passing only the options the running exporter has (they differ between
Blender versions: `export_animation_mode` is not in 3.4, for one)."""
import os

import bpy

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


def export_clip(context, armature, fmt, path):
    """Writes the clip of `armature` to `path` atomically; returns the path."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{path}: folder '{folder}' does not exist")
    stem, ext = os.path.splitext(path)
    temp = f"{stem}.a2b-tmp{ext}"
    select_performer(context, armature)
    try:
        if fmt.startswith("FBX"):
            op = bpy.ops.export_scene.fbx
            op(filepath=temp, **supported(op, {**FBX_COMMON, **FBX_PRESETS[fmt]}))
        else:
            op = bpy.ops.export_scene.gltf
            options = {**GLTF_COMMON, "export_format": "GLB" if fmt == "GLB" else "GLTF_SEPARATE"}
            op(filepath=temp, **supported(op, options))
        os.replace(temp, path)
        if fmt == "GLTF":  # the separate buffer keeps the temporary stem: rename it too
            old_bin, new_bin = f"{stem}.a2b-tmp.bin", f"{stem}.bin"
            if os.path.exists(old_bin):
                os.replace(old_bin, new_bin)
                with open(path) as f:
                    text = f.read()
                with open(path, "w") as f:
                    f.write(text.replace(os.path.basename(old_bin), os.path.basename(new_bin)))
    finally:
        for leftover in (temp, f"{stem}.a2b-tmp.bin"):
            if os.path.exists(leftover):
                os.remove(leftover)
    return path
