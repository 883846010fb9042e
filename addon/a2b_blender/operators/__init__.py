"""The add-on's operators: add a performer, bake a performance, export the
clip. Each reports a2b's errors in one sentence and cancels; anything
unexpected is printed with its traceback."""
import os
import traceback

import bpy

from ..core import native, paths
from ..properties import models_folder
from ..scene import bake as baking
from ..scene import bone_maps
from ..scene.export import export_clip
from ..scene.performer import build_performer
from ..scene.sound import active_sound_strip, sound_strips


def _refuse(cls, why):
    """poll() is False; Blender 3.0+ shows `why` on the disabled button."""
    if hasattr(cls, "poll_message_set"):
        cls.poll_message_set(why)
    return False


def _object_mode_and_native(cls, context, doing):
    if context.mode != "OBJECT":
        return _refuse(cls, f"Switch to Object Mode to {doing}")
    problem = native.problem()
    return _refuse(cls, problem) if problem else True


class A2B_OT_add_performer(bpy.types.Operator):
    bl_idname = "a2b.add_performer"
    bl_label = "Add Performer"
    bl_description = "Add the pianist or violinist, with the instrument, at the 3D cursor"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _object_mode_and_native(cls, context, "add a performer")

    def execute(self, context):
        settings = context.scene.a2b
        try:
            armature = build_performer(context, native.load(), paths.rig_file(settings.instrument),
                                       tuple(context.scene.cursor.location))
        except native.load().InvalidInput as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        settings.target = armature
        self.report({"INFO"}, f"Added {armature.name}")
        return {"FINISHED"}


class A2B_OT_bake_performance(bpy.types.Operator):
    bl_idname = "a2b.bake_performance"
    bl_label = "Bake Performance"
    bl_description = "Predict the performance from the recording and key it into a new Action of the armature"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _object_mode_and_native(cls, context, "bake"):
            return False
        # The cheap checks only (poll runs on every redraw); BakeRequest checks everything.
        settings = context.scene.a2b
        if settings.source == "FILE" and not settings.audio_path:
            return _refuse(cls, "Choose an audio file under Source")
        if settings.source == "STRIP" and active_sound_strip(context.scene) is None:
            return _refuse(cls, "Select a sound strip in the Sequencer, or bake from an audio file")
        target = settings.target or context.active_object
        if target is None or target.type != "ARMATURE":
            return _refuse(cls, "Add a performer, or choose an armature under Performer")
        return True

    def execute(self, context):
        return {"FINISHED"} if _bake_once(self, context) else {"CANCELLED"}


def _bake_once(operator, context, part=(0.0, 1.0)):
    """One bake with the scene's settings, reported through `operator`;
    `part` is the share of the progress bar it fills. True when it baked."""
    a2b = native.load()
    wm = context.window_manager
    low, high = part
    try:
        request = baking.BakeRequest(context, context.scene.a2b, a2b, models_folder(context))
        wm.progress_begin(0, 100)
        result = baking.compute(request, a2b, progress=lambda f: wm.progress_update(int(100 * (low + (high - low) * f))))
        action = baking.apply(request, result)
    except (baking.BakeError, ValueError) as error:
        operator.report({"ERROR"}, str(error))
        return False
    except Exception as error:  # a bug: say so, with the traceback on the console
        traceback.print_exc()
        operator.report({"ERROR"}, f"a2b: unexpected error: {error}")
        return False
    finally:
        wm.progress_end()
    for warning in result.get("warnings", []) + request.warnings:  # a silent recording, loose controls …
        operator.report({"WARNING"}, warning)
    context.scene.a2b.last_bake = baking.readout(request, action)
    operator.report({"INFO"}, f"Baked {context.scene.a2b.last_bake}")
    return True


class A2B_OT_bake_all_strips(bpy.types.Operator):
    bl_idname = "a2b.bake_all_strips"
    bl_label = "Bake Every Sound Strip"
    bl_description = ("Bake every sound strip of the Sequencer onto the armature, one take (Action) each, in the "
                      "order they start")
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _object_mode_and_native(cls, context, "bake"):
            return False
        if not sound_strips(context.scene):
            return _refuse(cls, "The Sequencer has no sound strips")
        return True if _target_armature(context) else _refuse(cls, "Add a performer, or choose an armature")

    def execute(self, context):
        scene, settings = context.scene, context.scene.a2b
        editor = scene.sequence_editor
        before = (settings.source, editor.active_strip)
        strips = sound_strips(scene)
        settings.source = "STRIP"
        try:
            for n, strip in enumerate(strips):
                editor.active_strip = strip
                if not _bake_once(self, context, (n / len(strips), (n + 1) / len(strips))):
                    self.report({"ERROR"}, f"stopped at sound strip '{strip.name}' ({n} of {len(strips)} baked)")
                    return {"CANCELLED"} if n == 0 else {"FINISHED"}
        finally:
            settings.source, editor.active_strip = before
        self.report({"INFO"}, f"Baked {len(strips)} sound strips into {len(strips)} takes")
        return {"FINISHED"}


def _target_armature(context):
    target = context.scene.a2b.target or context.active_object
    return target if target is not None and target.type == "ARMATURE" else None


class A2B_OT_propose_bone_map(bpy.types.Operator):
    bl_idname = "a2b.propose_bone_map"
    bl_label = "Propose"
    bl_description = "Propose a bone map from the target armature's bone names, to correct under Bone Map"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        problem = native.problem() or (None if _target_armature(context) else "Choose an armature under Performer")
        return _refuse(cls, problem) if problem else True

    def execute(self, context):
        a2b, settings, armature = native.load(), context.scene.a2b, _target_armature(context)
        bone_map = bone_maps.propose(a2b, armature)
        bone_maps.fill_pairs(a2b, settings, bone_map)
        settings.bone_map = "EDITED"
        placed = sum(1 for t in bone_map.bones.values() if t)
        self.report({"INFO"}, f"Proposed a bone map for '{armature.name}': {placed} of {len(bone_map.bones)} bones "
                              "placed")
        return {"FINISHED"}


class _BoneMapFile:
    """A file browser for a bone-map JSON (each operator declares filepath itself:
    Blender 3.4 reads an operator's properties from its own class only)."""

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


class A2B_OT_save_bone_map(_BoneMapFile, bpy.types.Operator):
    bl_idname = "a2b.save_bone_map"
    bl_label = "Save Bone Map"
    bl_description = "Save the edited bone map as a bone-map JSON file"
    bl_options = {"REGISTER"}
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        settings, armature = context.scene.a2b, _target_armature(context)
        try:
            bone_maps.save(native.load(), settings, bpy.path.abspath(self.filepath),
                           armature.name if armature else "edited")
        except bone_maps.BoneMapError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Saved the bone map to {os.path.basename(self.filepath)}")
        return {"FINISHED"}


class A2B_OT_load_bone_map(_BoneMapFile, bpy.types.Operator):
    bl_idname = "a2b.load_bone_map"
    bl_label = "Load Bone Map"
    bl_description = "Load a bone-map JSON file into the edited bone map"
    bl_options = {"REGISTER", "UNDO"}
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            bone_maps.load(native.load(), context.scene.a2b, bpy.path.abspath(self.filepath))
        except bone_maps.BoneMapError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        context.scene.a2b.bone_map = "EDITED"
        self.report({"INFO"}, f"Loaded the bone map {os.path.basename(self.filepath)}")
        return {"FINISHED"}


class A2B_OT_export_clip(bpy.types.Operator):
    bl_idname = "a2b.export_clip"
    bl_label = "Export Clip"
    bl_description = "Export the performer and its baked clip as FBX or glTF"
    bl_options = {"REGISTER"}

    @classmethod
    def poll(cls, context):
        settings = context.scene.a2b
        armature = settings.target
        if armature is None or armature.animation_data is None or armature.animation_data.action is None:
            return _refuse(cls, "Bake a performance first: the armature has no action to export")
        if not settings.export_path:
            return _refuse(cls, "Choose a file to export to")
        return True

    def execute(self, context):
        settings = context.scene.a2b
        try:
            path = export_clip(context, settings.target, settings.export_format, bpy.path.abspath(settings.export_path))
        except (ValueError, RuntimeError, OSError) as error:  # OSError: a full disk, a folder made read-only
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Exported {os.path.basename(path)}")
        return {"FINISHED"}


CLASSES = (A2B_OT_add_performer, A2B_OT_bake_performance, A2B_OT_bake_all_strips, A2B_OT_propose_bone_map, A2B_OT_save_bone_map,
           A2B_OT_load_bone_map, A2B_OT_export_clip)
