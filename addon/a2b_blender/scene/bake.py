"""The bake in Blender: check everything, compute the poses with the core, and
only then change the scene — a new Action named after the clip (the user's
actions, NLA tracks and keys stay as they were), the sound strip at the bake's
start, the frame range. A failure anywhere leaves the scene as it was."""
import os

import bpy
import numpy as np
from mathutils import Vector

from ..anim import curves
from ..anim.keys import ActionWriter, check_finite
from ..core import paths, retarget, timing
from . import bone_maps, controls, props, sound, takes
from .assigned import AssignedAction


class BakeError(Exception):
    """A problem the user can fix, in one sentence."""


# Which bones each part of the body covers (a2b rig names).
PARTS = {
    "bake_body": ("spine", "neck", "head"),
    "bake_arms": ("shoulder", "upper_arm", "forearm"),
    "bake_hands": ("hand",),
    "bake_fingers": ("thumb", "f_index", "f_middle", "f_ring", "f_pinky"),
}


def part_of(bone):
    stem = bone.split(".")[0]
    for part, stems in PARTS.items():
        if stem in stems:
            return part
    return "bake_body"


def find_target(available, name, bone_map):
    """The target bone that a2b bone `name` drives, among `available` (the
    rig's bone names, a list), or None; a bone map matches as the core does."""
    if bone_map is None:
        return name if name in available else None
    return bone_map.find_target(name, available) or None


def resolve_bones(armature, names, bone_map):
    """{a2b bone: target pose bone name}; raises BakeError naming what is missing."""
    available = armature.pose.bones.keys()
    resolved, missing = {}, []
    for name in names:
        wanted = name if bone_map is None else bone_map.bones.get(name)
        if wanted is None:
            continue  # the bone map says the target rig has no such bone: its rotation is not baked
        target = find_target(available, name, bone_map)
        if target is None:
            missing.append(wanted)
        else:
            resolved[name] = target
    if missing:
        shown = ", ".join(missing[:6]) + (f" and {len(missing) - 6} more" if len(missing) > 6 else "")
        raise BakeError(f"armature '{armature.name}' lacks bones the bake needs: {shown} (untick the parts it "
                        "lacks under Bake, or choose another bone map)")
    return resolved


class BakeRequest:
    """Everything a bake needs, checked, before anything is changed."""

    def __init__(self, context, settings, a2b, models_folder):
        scene = context.scene
        self.scene = scene
        self.warnings = []  # said after the bake
        self.switched = {}  # Rigify's switches set for the bake: {(pose bone, property): previous value}
        self.fps = timing.scene_fps(scene.render.fps, scene.render.fps_base)
        if settings.source == "STRIP":
            strip = sound.active_sound_strip(scene)
            if strip is None:
                raise BakeError("no active sound strip: select one in the Sequencer, or bake from a file")
            self.audio, offset, self.clip, self.temporary = sound.strip_source(scene, strip)
            self.strip = strip
            self.start = int(strip.frame_final_start)
            end = int(strip.frame_final_end)
            frames = list(range(self.start, end))
            self.zero_frame = strip.frame_start  # the scene frame of the recording's sample 0
            self.offset = offset
        else:
            if not settings.audio_path:
                raise BakeError("no audio file: choose one under Source")
            self.audio = os.path.normpath(bpy.path.abspath(settings.audio_path))
            self.clip = os.path.splitext(os.path.basename(self.audio))[0]
            self.temporary = False
            self.strip = None
            self.start = settings.start_frame
            self.zero_frame = self.start
            self.offset = 0.0
            frames = None
        try:
            self._check(context, settings, a2b, models_folder, frames)
        except BaseException:
            self.remove_temporary()
            raise

    def remove_temporary(self):
        """Removes the packed sound's temporary copy, if the bake made one."""
        if self.temporary and os.path.exists(self.audio):
            os.remove(self.audio)

    def _check(self, context, settings, a2b, models_folder, frames):
        """The rest of the checks (the packed sound's copy is removed if one fails)."""
        if not os.path.isfile(self.audio):
            raise BakeError(f"{self.audio}: no such file")
        try:
            info = a2b.audio_info(self.audio)
        except a2b.InvalidInput as error:
            raise BakeError(str(error)) from None
        self.duration = info["seconds"]
        if frames is None:
            frames = timing.frames_for(a2b, info, self.start, self.fps)
        if not frames:
            raise BakeError(f"{self.audio}: shorter than one frame at {self.fps:g} fps")
        self.frames = np.asarray(frames, dtype=np.float64)
        delay = settings.delay_ms / 1000.0
        # The motion at scene frame f is the pose for recording time t − delay.
        self.times = a2b.frame_seconds(self.frames - self.zero_frame, self.fps) + self.offset - delay

        self.instrument = settings.instrument
        self.model = bpy.path.abspath(settings.model_path) if settings.model_path else os.path.join(
            models_folder, f"{settings.instrument}.safetensors")
        if not os.path.isfile(self.model):
            raise BakeError(f"{self.model}: no such model file (set Model under Bake, or the models folder in the "
                            "add-on preferences)")
        self.rig = paths.rig_file(settings.instrument)

        armature = settings.target or context.active_object
        if armature is None or armature.type != "ARMATURE":
            raise BakeError("no target armature: add a performer or choose an armature under Performer")
        if armature.library is not None:
            raise BakeError(f"armature '{armature.name}' is linked from {armature.library.filepath}: "
                            "make a library override to bake onto it")
        data = armature.animation_data
        if data is not None and data.use_tweak_mode:
            raise BakeError(f"armature '{armature.name}' is in NLA tweak mode: leave it (Tab in the NLA editor) first")
        self.armature = armature
        self.parts = {part for part in PARTS if getattr(settings, part)}
        if not self.parts:
            raise BakeError("nothing to bake: tick at least one of Body, Arms, Hands, Fingers")
        try:
            self.bone_map = bone_maps.for_bake(a2b, settings, armature)
        except bone_maps.BoneMapError as error:
            raise BakeError(str(error)) from None
        self.a2b = a2b
        self.reduction = reduction_of(settings)
        self.sync_audio = settings.sync_audio
        self.mute_earlier = settings.earlier_takes == "MUTE"
        self.take_strips = settings.take_strips
        self.smoothing = settings.smoothing_hz


def reduction_of(settings):
    """The Curves settings as key-reduction options, or None to key every frame."""
    if not settings.reduce_keys:
        return None
    return curves.Reduction(tolerance_degrees=settings.reduce_tolerance, bezier=settings.key_interpolation == "BEZIER",
                            step=2 if settings.key_step == "TWOS" else 1, drop_constant=settings.drop_constant)


def compute(request, a2b, progress=None):
    """The poses, from the core (no scene change); with a bone map also the
    a2b rig itself, which the retarget starts from."""
    try:
        result = a2b.bake_poses(request.rig, request.times.tolist(), audio=request.audio, model=request.model,
                                smoothing_hz=request.smoothing, progress=progress)
        if request.bone_map is not None:
            result["rig"] = a2b.load_rig(request.rig)
    except (a2b.InvalidInput, a2b.Error) as error:
        raise BakeError(str(error)) from None
    finally:
        request.remove_temporary()  # the core has read the audio
    check_finite("the baked rotations", result["rotations"])
    return result


def a2b_channels(request, result):
    """{pose bone: {property: values [F, n]}} for an a2b rig: the core's pose rotations as they are."""
    names = [b for b in result["bones"] if part_of(b) in request.parts]
    resolve_bones(request.armature, names, None)
    # Only bones with constraints can be overridden: the probe turns just those.
    constrained = [b for b in names if any(not c.mute and c.influence > 0
                                           for c in request.armature.pose.bones[b].constraints)]
    if constrained:
        refuse_overridden(request.armature, controls.probe(bpy.context, request.armature,
                                                           {b: b for b in constrained}).overridden)
    index = {b: i for i, b in enumerate(result["bones"])}
    return {b: {"rotation_quaternion": result["rotations"][:, index[b], :]} for b in names}


def measured_target(request, pairs, keyed):
    """The target's keyed bones as keying them moves them (scene/controls.py):
    Rigify's IK/FK switches set to FK first (put back by SceneChanges if the
    bake fails); refuses bones a constraint overrides, and controls whose
    deform bone does not follow them, by name."""
    armature = request.armature
    request.switched = controls.switch_to_fk(armature)
    try:
        followers = {t: controls.follower_of(armature, a, t) for a, t in pairs.items()}
        measured = controls.probe(bpy.context, armature, followers)
        refuse_overridden(armature, [b for b in measured.overridden if b in keyed])
        refuse_unfollowed(armature, measured.unfollowed)
    except BaseException:
        controls.restore_switches(armature, request.switched)
        raise
    for bone, carrier in measured.loose.items():
        request.warnings.append(f"'{bone}' turns with '{carrier}' only in part (constraints): its keys may be off")
    return measured


def refuse_overridden(armature, overridden):
    if overridden:
        raise BakeError(f"armature '{armature.name}': constraints decide the pose of {controls.shown(overridden)}, "
                        "so keys there would move nothing: bake onto the rig's controls (Bone Map: Proposed)")


def refuse_unfollowed(armature, unfollowed):
    if unfollowed:
        pairs_shown = controls.shown(f"{d} does not turn with {c}" for c, d in unfollowed.items())
        raise BakeError(f"armature '{armature.name}': {pairs_shown}: key the bones that move the deform bones")


def retargeted_channels(request, result):
    """{pose bone: {property: values [F, n]}} for a user's rig through the bone
    map: the rest-pose retarget (core/retarget.py) of every mapped bone the rig
    has, keyed for the parts asked for; the hips' location with the body."""
    armature, bone_map = request.armature, request.bone_map
    ticked = [b for b in result["bones"] if part_of(b) in request.parts]
    required = resolve_bones(armature, ticked, bone_map)  # a missing bone of a ticked part is an error
    source = retarget.Rig(result["rig"]["bones"])
    available = armature.pose.bones.keys()
    pairs = {name: t for name in source.order if (t := find_target(available, name, bone_map)) is not None}
    keyed = set(required.values()) | {pairs[b] for b in pairs if b not in result["bones"]
                                      and part_of(b) in request.parts}  # the legs: posed as a2b's rest
    local = {b: result["rotations"][:, i, :] for i, b in enumerate(result["bones"])}
    up = armature.matrix_world.to_3x3().inverted_safe() @ Vector((0.0, 0.0, 1.0))
    target = measured_target(request, pairs, keyed)
    try:
        bases, placement = retarget.retarget(source, target.rig(), pairs, local, tuple(up))
    except retarget.RetargetError as error:
        controls.restore_switches(armature, request.switched)
        raise BakeError(f"armature '{armature.name}': {error}") from None
    channels = {t: {"rotation_quaternion": bases[t]} for t in pairs.values() if t in keyed}
    # The hips are placed only when nothing keyed carries them: Rigify's hips
    # control hangs from the spine's FK pivot, and moving it bends the spine.
    if placement is not None and "bake_body" in request.parts and target.parent[placement[0]] is None:
        hips, location = placement
        channels.setdefault(hips, {})["location"] = np.tile(location, (len(request.frames), 1))
    return channels


class SceneChanges:
    """What apply() changes, remembered first, so that a failure anywhere in
    it puts the scene back as it was: the armature's action (and slot), the
    previous action's fake user, the bones' rotation modes, the sound strip
    (and the sequence editor, when the bake made it), the frame range."""

    def __init__(self, request, bones):
        armature, scene = request.armature, request.scene
        self.request = request
        self.assigned = AssignedAction(armature)
        # Changing a bone's rotation mode converts its rotation: keep the values too.
        self.modes = {b: (armature.pose.bones[b].rotation_mode, tuple(armature.pose.bones[b].rotation_quaternion),
                          tuple(armature.pose.bones[b].rotation_euler), tuple(armature.pose.bones[b].rotation_axis_angle))
                      for b in bones}
        # A location the bake sets as a constant (key reduction drops its F-curve).
        self.locations = {b: tuple(pb.location) for b, pb in armature.pose.bones.items()}
        self.had_editor = scene.sequence_editor is not None
        self.range = (scene.frame_start, scene.frame_end)
        self.sync_mode = scene.sync_mode
        self.muted_strips, self.track, self.muted_tracks = [], None, []
        self.strip = None
        self.switched = request.switched

    def restore(self):
        armature, scene = self.request.armature, self.request.scene
        for item in self.muted_strips + self.muted_tracks:
            item.mute = False
        if self.track is not None:
            armature.animation_data.nla_tracks.remove(self.track)
        if self.strip is not None:
            strip_sound = self.strip.sound
            sound.strips(scene).remove(self.strip)
            if strip_sound is not None and strip_sound.users == 0:
                bpy.data.sounds.remove(strip_sound)
        if not self.had_editor and scene.sequence_editor is not None:
            scene.sequence_editor_clear()
        self.assigned.restore(armature)
        for bone, location in self.locations.items():
            armature.pose.bones[bone].location = location
        for bone, (mode, quaternion, euler, axis_angle) in self.modes.items():
            pose_bone = armature.pose.bones[bone]
            pose_bone.rotation_mode = mode
            pose_bone.rotation_quaternion, pose_bone.rotation_euler = quaternion, euler
            pose_bone.rotation_axis_angle = axis_angle
        scene.frame_start, scene.frame_end = self.range
        scene.sync_mode = self.sync_mode
        controls.restore_switches(armature, self.switched)


def readout(request, action):
    """One line on what the bake made, for the report and the panel."""
    w = request.written
    fps = f"{request.fps:.3f}".rstrip("0").rstrip(".")
    line = f"{action.name}: {len(request.frames)} frames at {fps} fps, {w.keys_after} keys on {w.bones} bones"
    if request.reduction is not None:
        line += f" (from {w.keys_before}, within {w.degrees:.2f}°)"
    p = request.prop_written
    if p.bones:
        line += f"; {p.keys_after} keys on {p.bones} props"
        if request.reduction is not None:
            line += f" (within {p.degrees:.2f}°, {1000 * p.distance:.2f} mm)"
    return line


def apply(request, result):
    """Writes the bake into the scene; returns the new Action. On any failure
    the scene is put back as it was (SceneChanges) and the error raised."""
    channels = (a2b_channels if request.bone_map is None else retargeted_channels)(request, result)
    changes = SceneChanges(request, [b for b, p in channels.items() if "rotation_quaternion" in p])
    writer = ActionWriter(request.armature, request.clip)
    prop_keys = props.PropKeys(request, result)
    try:
        request.written = curves.write_channels(writer, channels, request.frames, request.a2b, request.reduction)
        request.prop_written = prop_keys.write(request)
        for bone in changes.modes:
            request.armature.pose.bones[bone].rotation_mode = "QUATERNION"
        action = writer.assign()
        curves.set_constants(request.armature, request.written.constants)
        scene = request.scene
        heard = request.strip or sound.find_sound_strip(scene, request.audio, request.start)
        if heard is None:
            heard = changes.strip = sound.add_sound_strip(scene, request.clip, request.audio, request.start,
                                                          len(request.frames))
        takes.tag(heard, request.armature)
        span = (request.frames[0], request.frames[-1] + 1)
        if request.mute_earlier:
            changes.muted_strips = takes.mute_earlier_sounds(sound.strips(scene), request.armature, heard, span)
        if request.take_strips:
            changes.track, changes.muted_tracks = takes.push_take(request.armature, action, request.start, span)
        prop_keys.assign(request, span)
        scene.frame_start = int(request.frames[0])
        scene.frame_end = int(request.frames[-1])
        if request.sync_audio:
            scene.sync_mode = "AUDIO_SYNC"  # a slow viewport drops frames rather than drift from the sound
    except BaseException:  # also KeyboardInterrupt: Ctrl+C in a background Blender's console
        changes.restore()
        prop_keys.restore()
        writer.discard()
        raise
    return action
