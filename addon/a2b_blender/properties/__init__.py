"""Settings: Scene.a2b (what to bake, onto what, how) and the add-on
preferences (where the models are)."""
import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from ..core import paths

ADDON_PACKAGE = __package__.rsplit(".", 1)[0]


def _is_armature(self, obj):
    return obj.type == "ARMATURE"


class A2B_BonePair(bpy.types.PropertyGroup):
    """One row of the bone map edited in the panel: an a2b bone and the target's bone it drives."""
    a2b_bone: StringProperty(name="a2b Bone", description="The a2b (Rigify metarig) bone")
    target: StringProperty(name="Target Bone", description="The target armature's bone it drives; empty: none")


class A2B_Settings(bpy.types.PropertyGroup):
    source: EnumProperty(
        name="Source",
        description="Where the recording comes from",
        items=[("FILE", "Audio File", "Bake from an audio file; its sound strip is added at the start frame"),
               ("STRIP", "Sound Strip", "Bake from the active sound strip of the sequencer, at its start and trims")],
        default="FILE")
    audio_path: StringProperty(
        name="Audio", subtype="FILE_PATH",
        description="The recording of solo piano or violin (WAV, FLAC, Ogg, MP3, AIFF; relative paths are "
                    "relative to the .blend)")
    instrument: EnumProperty(
        name="Instrument", description="Which performer plays the recording",
        items=[("piano", "Piano", "A seated pianist at a grand piano"),
               ("violin", "Violin", "A standing violinist, violin under the chin, bow in the right hand")],
        default="piano")
    model_path: StringProperty(
        name="Model", subtype="FILE_PATH",
        description="A model file (.safetensors); empty: <instrument>.safetensors in the models folder of the "
                    "add-on preferences")
    target: PointerProperty(
        name="Armature", type=bpy.types.Object, poll=_is_armature,
        description="The armature to bake onto: an a2b performer, or your own rig through a bone map")
    bone_map: EnumProperty(
        name="Bone Map", description="How the target's bones are named",
        items=[("a2b", "a2b (Metarig)", "The a2b performer's own bone names (Rigify human metarig)"),
               ("mixamo", "Mixamo", "Mixamo characters (mixamorig:, mixamorig1: or mixamorig_ prefixes)"),
               ("rigify", "Rigify (DEF-)", "A generated Rigify rig's deform bones (refused: its constraints move "
                "them; use Proposed to key its FK controls)"),
               ("PROPOSED", "Proposed", "A map a2b proposes from the target's bone names when it bakes (Rigify "
                "controls, Mixamo, Unreal, CC/iClone, VRM and other names)"),
               ("EDITED", "Edited", "The map under Bone Map below: proposed, corrected by hand, loaded or saved as "
                "a bone-map JSON")],
        default="a2b")
    bone_pairs: CollectionProperty(type=A2B_BonePair, name="Bone Map",
                                   description="The edited bone map: a2b bone → target bone")
    start_frame: IntProperty(
        name="Start Frame", default=1,
        description="Scene frame at which the recording's first sample plays (File source)")
    smoothing_hz: FloatProperty(
        name="Cut-off (Hz)", default=6.0, min=0.0, soft_max=20.0, unit="NONE",
        description="Smoothing: the cut-off of the zero-phase low-pass on the predicted motion, in Hz; 0 turns "
                    "it off")
    delay_ms: FloatProperty(
        name="Delay (ms)", default=0.0, soft_min=-500.0, soft_max=500.0,
        description="Shifts the motion against the audio, in milliseconds (positive: the motion comes later)")
    reduce_keys: BoolProperty(
        name="Reduce Keys", default=False,
        description="Thin the keys to what the tolerance needs (off: a key on every frame)")
    reduce_tolerance: FloatProperty(
        name="Tolerance", default=0.5, min=0.0, max=90.0, soft_max=5.0, precision=2,
        description="Largest turn, in degrees, by which a reduced bone may differ from the bake in any frame")
    key_interpolation: EnumProperty(
        name="Keys", description="How the reduced keys interpolate",
        items=[("BEZIER", "Bezier", "Smooth curves, handles along the baked motion"),
               ("LINEAR", "Linear", "Straight lines between keys")],
        default="BEZIER")
    key_step: EnumProperty(
        name="On", description="Which frames may hold a key",
        items=[("ONES", "Ones", "Any frame"), ("TWOS", "Twos", "Every second frame from the first")],
        default="ONES")
    drop_constant: BoolProperty(
        name="Drop Constant Channels", default=True,
        description="A channel that never moves gets no F-curve; its value is set on the bone")
    take_strips: BoolProperty(
        name="Take Strips", default=False,
        description="Put each bake into an NLA track of its own (named after the take) and mute the earlier "
                    "takes' tracks")
    earlier_takes: EnumProperty(
        name="Earlier Takes", description="What the sound strips of this armature's earlier takes do",
        items=[("MUTE", "Mute", "Only the new take is heard"),
               ("KEEP", "Keep Playing", "The earlier takes' sound strips keep playing")],
        default="MUTE")
    sync_audio: BoolProperty(
        name="Sync to Audio", default=True,
        description="Set the scene's playback to sync with the audio (frames are dropped when the viewport is "
                    "slow), so that the motion stays with the recording")
    last_bake: StringProperty(
        name="Last Bake", default="", options={"SKIP_SAVE"},
        description="What the last bake made: take, frames, frame rate, keys, bones")
    bake_body: BoolProperty(name="Body", default=True, description="Bake the spine, neck and head")
    bake_arms: BoolProperty(name="Arms", default=True, description="Bake shoulders, upper arms and forearms")
    bake_hands: BoolProperty(name="Hands", default=True, description="Bake the hands' rotation")
    bake_fingers: BoolProperty(name="Fingers", default=True, description="Bake the fingers and thumbs")
    export_format: EnumProperty(
        name="Format", description="What to export the baked clip as",
        items=[("FBX_UNITY", "FBX for Unity", "FBX, Y up, 1 unit = 1 m, baked animation, deform bones only"),
               ("FBX_UNREAL", "FBX for Unreal", "FBX, Z up, centimetre scale, baked animation, deform bones only"),
               ("GLB", "glTF Binary", "glTF 2.0 binary (.glb) with the animation, constraints sampled"),
               ("GLTF", "glTF Separate", "glTF 2.0 (.gltf) with separate buffers")],
        default="GLB")
    export_path: StringProperty(
        name="Export To", subtype="FILE_PATH", description="The file the clip is exported to")


def default_models_folder():
    return paths.MODELS_DIR


class A2B_Preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    models_folder: StringProperty(
        name="Models Folder", subtype="DIR_PATH", default="",
        description="Folder with piano.safetensors and violin.safetensors; empty: the models shipped with the add-on")

    def draw(self, context):
        self.layout.prop(self, "models_folder")


def preferences(context):
    addon = context.preferences.addons.get(ADDON_PACKAGE)
    return addon.preferences if addon else None


def models_folder(context):
    prefs = preferences(context)
    folder = prefs.models_folder if prefs and prefs.models_folder else default_models_folder()
    return bpy.path.abspath(folder)


CLASSES = (A2B_BonePair, A2B_Settings, A2B_Preferences)


def register_properties():
    bpy.types.Scene.a2b = PointerProperty(type=A2B_Settings)


def unregister_properties():
    del bpy.types.Scene.a2b
