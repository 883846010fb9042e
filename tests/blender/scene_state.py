"""Everything a bake could change in a Blender file, as plain JSON-able data,
so that tests can say "exactly as it was": every object (type, parent,
transform, constraints with their targets, animation data with its action,
slot and NLA tracks and strips), every pose bone's rotation mode and pose,
every action (users, fake user, each F-curve's path, index and keys), every
sound, the scene's frame range and current frame, and its sequencer strips.

Runs inside Blender: the tests prepend this file's source to the code they
hand to blender_run.run_in_blender or to a window driver; state_difference
also runs outside Blender."""
import hashlib


def _rounded(values, digits=6):
    return [round(float(v), digits) for v in values]


def _keys_digest(fcurve):
    h = hashlib.sha1()
    for k in fcurve.keyframe_points:
        h.update(repr((tuple(_rounded(k.co)), k.interpolation, tuple(_rounded(k.handle_left)),
                       tuple(_rounded(k.handle_right)))).encode())
    return h.hexdigest()


def _fcurves(action):
    from a2b_blender.anim.keys import action_fcurves

    return sorted((fc.data_path, fc.array_index, len(fc.keyframe_points), _keys_digest(fc))
                  for fc in action_fcurves(action))


def _animation(obj):
    data = obj.animation_data
    if data is None:
        return None
    slot = getattr(data, "action_slot", None)
    return {
        "action": data.action.name if data.action else None,
        "slot": slot.identifier if slot is not None else None,
        "tweak": data.use_tweak_mode,
        "tracks": [(t.name, t.mute, [(s.name, s.action.name if s.action else None, s.frame_start, s.frame_end)
                                      for s in t.strips]) for t in data.nla_tracks],
    }


def _constraints(owner):
    out = []
    for c in owner.constraints:
        target = getattr(c, "target", None)
        out.append((c.name, c.type, c.mute, target.name if target else None, getattr(c, "subtarget", "")))
    return out


def scene_state():
    import bpy

    scene = bpy.context.scene
    bpy.context.view_layer.update()  # evaluated transforms (constraints), not whatever was last drawn
    objects = {}
    for obj in bpy.data.objects:
        entry = {
            "type": obj.type,
            "parent": obj.parent.name if obj.parent else None,
            "parent_bone": obj.parent_bone,
            "matrix": _rounded(v for row in obj.matrix_world for v in row),
            "constraints": _constraints(obj),
            "animation": _animation(obj),
        }
        if obj.type == "ARMATURE" and obj.pose is not None:
            entry["pose"] = {b.name: (b.rotation_mode, _rounded(b.rotation_quaternion), _rounded(b.rotation_euler),
                                      _rounded(b.location), _constraints(b)) for b in obj.pose.bones}
        objects[obj.name] = entry
    editor = scene.sequence_editor
    strips = None
    if editor is not None:
        collection = editor.strips if hasattr(editor, "strips") else editor.sequences
        strips = sorted((s.name, s.type, s.channel, s.frame_start, s.frame_final_start, s.frame_final_end,
                         getattr(getattr(s, "sound", None), "name", None)) for s in collection)
    return {
        "objects": objects,
        "actions": {a.name: {"users": a.users, "fake_user": a.use_fake_user, "fcurves": _fcurves(a)}
                    for a in bpy.data.actions},
        "sounds": sorted(s.name for s in bpy.data.sounds),
        "scene": {"frame_start": scene.frame_start, "frame_end": scene.frame_end, "frame_current": scene.frame_current,
                  "fps": [scene.render.fps, scene.render.fps_base], "strips": strips},
    }


def state_difference(before, after, path=""):
    """The first place where two states differ, as a readable path, or None."""
    if type(before) is not type(after):
        return f"{path}: {before!r} -> {after!r}"
    if isinstance(before, dict):
        for key in sorted(set(before) | set(after), key=str):
            if key not in before or key not in after:
                return f"{path}/{key}: {'added' if key in after else 'removed'}"
            found = state_difference(before[key], after[key], f"{path}/{key}")
            if found:
                return found
        return None
    if before != after:
        return f"{path}: {str(before)[:200]} -> {str(after)[:200]}"
    return None
