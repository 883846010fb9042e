"""The bake's VSE sources whose paths are not plain (Blender 3.4, bpy 4.5 and
5.0): a sound strip whose path is relative to the .blend ('//audio.flac'),
the .blend saved and opened again from another working folder; the same
sound packed into the .blend with the file deleted (the core reads a
temporary copy, removed after the bake); a relative path to a file that is
gone, refused naming the path resolved against the .blend. The strip's
start, trims and 29.97 fps are in test_bake_addon.py."""
import shutil
import textwrap

from test_bake_addon import FPS, SETUP, inputs  # noqa: F401  (the fixture is used by name)


def test_relative_and_packed_sound_strips(blender, inputs, tmp_path):  # noqa: F811
    project, elsewhere, scratch = tmp_path / "project", tmp_path / "elsewhere", tmp_path / "scratch"
    for folder in (project, elsewhere, scratch):
        folder.mkdir()
    shutil.copy(inputs["audio"], project / "audio.flac")
    shutil.copy(inputs["audio"], project / "gone.flac")
    info = blender(SETUP.format(fps=FPS, **inputs) + textwrap.dedent(f"""
        import os, tempfile
        from a2b_blender.scene import sound
        project, elsewhere, scratch = {str(project)!r}, {str(elsewhere)!r}, {str(scratch)!r}
        blend = os.path.join(project, "scene.blend")
        tempfile.tempdir = scratch  # where a packed sound's copy goes

        def hand_curve(arm):
            curves = action_fcurves(arm.animation_data.action)
            fc = next(c for c in curves if c.data_path == 'pose.bones["hand.L"].rotation_quaternion'
                      and c.array_index == 0)
            return [k.co[1] for k in fc.keyframe_points]

        def state():  # SETUP's fingerprint() holds the scene of the first file
            scene = bpy.context.scene
            return (sorted(a.name for a in bpy.data.actions), sorted(s.name for s in sound.strips(scene)),
                    scene.frame_start, scene.frame_end)

        def reopen():
            bpy.ops.wm.save_as_mainfile(filepath=blend)
            os.chdir(elsewhere)  # '//' must resolve against the .blend, not the working folder
            bpy.ops.wm.open_mainfile(filepath=blend)
            scene = bpy.context.scene
            return scene, scene.a2b, scene.sequence_editor.active_strip

        bpy.ops.a2b.add_performer()
        strip = sound.add_sound_strip(scene, "take", os.path.join(project, "audio.flac"), 1)
        scene.sequence_editor.active_strip = strip
        settings.source = "STRIP"
        bpy.ops.wm.save_as_mainfile(filepath=blend)
        strip.sound.filepath = "//audio.flac"
        scene, settings, strip = reopen()
        relative_path = strip.sound.filepath
        relative = call(bpy.ops.a2b.bake_performance)
        arm = settings.target
        relative_action, relative_keys = arm.animation_data.action.name, hand_curve(arm)

        strip.sound.pack()
        os.remove(os.path.join(project, "audio.flac"))
        scene, settings, strip = reopen()
        is_packed = strip.sound.packed_file is not None
        packed = call(bpy.ops.a2b.bake_performance)
        arm = settings.target
        packed_action, packed_keys = arm.animation_data.action.name, hand_curve(arm)
        left_over = os.listdir(scratch)

        gone = sound.add_sound_strip(scene, "gone", os.path.join(project, "gone.flac"), 1)
        gone.sound.filepath = "//gone.flac"
        scene.sequence_editor.active_strip = gone
        os.remove(os.path.join(project, "gone.flac"))
        before = state()
        missing = call(bpy.ops.a2b.bake_performance)
        result({{"relative_path": relative_path, "relative": relative, "relative_action": relative_action,
                 "is_packed": is_packed, "packed": packed, "packed_action": packed_action,
                 "same_keys": packed_keys == relative_keys, "keys": len(packed_keys), "left_over": left_over,
                 "missing": missing, "unchanged": before == state(), "cwd": os.getcwd()}})
    """))
    assert info["relative_path"] == "//audio.flac"
    assert info["relative"][0] == ["FINISHED"], info["relative"]
    assert info["relative_action"] == "audio"
    assert info["is_packed"] and info["packed"][0] == ["FINISHED"], info["packed"]
    assert info["packed_action"] == "audio.001"  # named after the sound, not its temporary copy
    assert info["same_keys"] and info["keys"] == 480
    assert info["left_over"] == []
    status, message = info["missing"]
    assert status == ["CANCELLED"] and info["unchanged"]
    assert f"{project / 'gone.flac'}: no such file" in message and len(message.strip().splitlines()) == 1, message
