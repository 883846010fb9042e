"""The "a2b" tab of the 3D Viewport's sidebar: a main panel (which says, in
words, when the native core cannot load) with sub-panels Source, Performer,
Bake and Export, as Blender's own panels are laid out."""
import bpy

from ..core import native
from ..scene.sound import active_sound_strip


class A2B_PT_main(bpy.types.Panel):
    bl_label = "a2b"
    bl_idname = "A2B_PT_main"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "a2b"

    def draw(self, context):
        layout = self.layout
        problem = native.problem()
        if problem:
            box = layout.box()
            box.alert = True
            box.label(text="a2b cannot bake:", icon="ERROR")
            for line in _wrap(problem, 42):
                box.label(text=line)
        else:
            layout.label(text=f"a2b {native.load().__version__}", icon="SOUND")


def _wrap(text, width):
    words, lines, line = text.split(), [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return lines + [line] if line else lines


def _split(panel, context):
    """(Scene.a2b, the panel's layout with labels left of the fields, as Blender's own panels)."""
    layout = panel.layout
    layout.use_property_split = True
    layout.use_property_decorate = False
    return context.scene.a2b, layout


class _SubPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "a2b"
    bl_parent_id = "A2B_PT_main"


class A2B_PT_source(_SubPanel, bpy.types.Panel):
    bl_label = "Source"
    bl_idname = "A2B_PT_source"

    def draw(self, context):
        settings, layout = _split(self, context)
        layout.prop(settings, "source", expand=True)
        if settings.source == "FILE":
            layout.prop(settings, "audio_path")
            layout.prop(settings, "start_frame")
        else:
            strip = active_sound_strip(context.scene)
            if strip is None:
                layout.label(text="Select a sound strip in the Sequencer", icon="INFO")
            else:
                layout.label(text=f"{strip.name}: frame {strip.frame_final_start}", icon="SOUND")


class A2B_PT_performer(_SubPanel, bpy.types.Panel):
    bl_label = "Performer"
    bl_idname = "A2B_PT_performer"

    def draw(self, context):
        settings, layout = _split(self, context)
        layout.prop(settings, "instrument")
        layout.operator("a2b.add_performer", icon="ARMATURE_DATA")
        layout.prop(settings, "target")
        layout.prop(settings, "bone_map")
        row = layout.row(align=True)
        row.operator("a2b.propose_bone_map", icon="BONE_DATA")
        row.operator("a2b.load_bone_map", text="Load", icon="FILE_FOLDER")
        row.operator("a2b.save_bone_map", text="Save", icon="FILE_TICK")


class A2B_PT_bone_map(_SubPanel, bpy.types.Panel):
    """The edited bone map, one row per a2b bone: the target's bone it drives, picked from the armature."""
    bl_label = "Bone Map"
    bl_idname = "A2B_PT_bone_map"
    bl_parent_id = "A2B_PT_performer"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context):
        return context.scene.a2b.bone_map == "EDITED"

    def draw(self, context):
        settings = context.scene.a2b
        layout = self.layout
        armature = settings.target or context.active_object
        if len(settings.bone_pairs) == 0:
            layout.label(text="Press Propose, or Load a bone map", icon="INFO")
            return
        column = layout.column(align=True)
        for pair in settings.bone_pairs:
            if armature is not None and armature.type == "ARMATURE":
                column.prop_search(pair, "target", armature.data, "bones", text=pair.a2b_bone)
            else:
                column.prop(pair, "target", text=pair.a2b_bone)


class A2B_PT_bake(_SubPanel, bpy.types.Panel):
    bl_label = "Bake"
    bl_idname = "A2B_PT_bake"

    def draw(self, context):
        settings, layout = _split(self, context)
        layout.prop(settings, "model_path")
        layout.prop(settings, "smoothing_hz")
        layout.prop(settings, "delay_ms")
        column = layout.column(heading="Parts", align=True)
        for part in ("bake_body", "bake_arms", "bake_hands", "bake_fingers"):
            column.prop(settings, part)
        layout.operator("a2b.bake_performance", icon="RENDER_ANIMATION")
        layout.operator("a2b.bake_all_strips", icon="SEQUENCE")
        if settings.last_bake:
            box = layout.box()
            for line in _wrap(settings.last_bake, 36):
                box.label(text=line)


class _BakeOptions(_SubPanel):
    """A closed sub-panel of Bake, so that the Bake buttons stay in view."""
    bl_parent_id = "A2B_PT_bake"
    bl_options = {"DEFAULT_CLOSED"}


class A2B_PT_curves(_BakeOptions, bpy.types.Panel):
    """Key reduction: the curves an animator edits."""
    bl_label = "Curves"
    bl_idname = "A2B_PT_curves"

    def draw_header(self, context):
        self.layout.prop(context.scene.a2b, "reduce_keys", text="")

    def draw(self, context):
        settings, layout = _split(self, context)
        layout.enabled = settings.reduce_keys
        layout.prop(settings, "reduce_tolerance", text="Tolerance (°)")
        layout.prop(settings, "key_interpolation")
        layout.row().prop(settings, "key_step", expand=True)
        layout.prop(settings, "drop_constant", text="Drop Constant")


class A2B_PT_takes(_BakeOptions, bpy.types.Panel):
    """Takes and playback: NLA tracks per take, what earlier takes' sounds do, audio sync."""
    bl_label = "Takes & Playback"
    bl_idname = "A2B_PT_takes"

    def draw(self, context):
        settings, layout = _split(self, context)
        layout.prop(settings, "sync_audio")
        layout.prop(settings, "take_strips")
        layout.prop(settings, "earlier_takes", text="Earlier")


class A2B_PT_export(_SubPanel, bpy.types.Panel):
    bl_label = "Export"
    bl_idname = "A2B_PT_export"

    def draw(self, context):
        settings, layout = _split(self, context)
        layout.prop(settings, "export_format")
        layout.prop(settings, "export_path")
        layout.operator("a2b.export_clip", icon="EXPORT")


CLASSES = (A2B_PT_main, A2B_PT_source, A2B_PT_performer, A2B_PT_bone_map, A2B_PT_bake, A2B_PT_curves, A2B_PT_takes,
           A2B_PT_export)
