"""The "a2b" tab of the 3D Viewport's sidebar: a main panel (which says, in
words, when the native core cannot load) with sub-panels Source, Performer,
Bake and Export, as Blender's own panels are laid out."""
import blf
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
            for line in _wrap(context, problem, _box_text_width(context)):
                box.label(text=line)
        else:
            layout.label(text=f"a2b {native.load().__version__}", icon="SOUND")


def _text_width(context, text):
    """Pixels `text` takes in the UI's font, at the UI's scale."""
    size = context.preferences.ui_styles[0].widget.points * context.preferences.system.ui_scale
    try:
        blf.size(0, size)
    except TypeError:  # Blender 3.4 still wants the dpi
        blf.size(0, size, 72)
    return blf.dimensions(0, text)[0]


def _box_text_width(context):
    """What a line of text in a box of the sidebar may take: the region less the category tabs, the
    panel's and the box's margins and the label's padding (4.5 units of 20 px × the UI scale)."""
    return context.region.width - 4.5 * 20 * context.preferences.system.ui_scale


def _wrap(context, text, width):
    """`text` broken at spaces into lines no wider than `width` pixels in the UI font, so that
    they fit the sidebar at any width."""
    words, lines, line = text.split(), [], ""
    for word in words:
        longer = f"{line} {word}".strip()
        if line and _text_width(context, longer) > width:
            lines.append(line)
            line = word
        else:
            line = longer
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
        row = layout.row()
        row.use_property_split = False  # the two choices take the whole width (in the value column they are cut)
        row.prop(settings, "source", expand=True)
        if settings.source == "FILE":
            layout.prop(settings, "audio_path")
            layout.prop(settings, "start_frame")
        else:
            strip = active_sound_strip(context.scene)
            if strip is None:
                for number, line in enumerate(_wrap(context, "Select a sound strip in the Sequencer",
                                                    _box_text_width(context))):
                    layout.label(text=line, icon="INFO" if number == 0 else "BLANK1")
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
        row = layout.row(align=True)  # no icons: with them the three do not fit the default width
        row.operator("a2b.propose_bone_map")
        row.operator("a2b.load_bone_map", text="Load")
        row.operator("a2b.save_bone_map", text="Save")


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
            for line in _wrap(context, settings.last_bake, _box_text_width(context)):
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
        layout.prop(settings, "reduce_tolerance", text="Within (°)")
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
