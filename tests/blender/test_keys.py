"""The one key-writing helper, in Blender 3.4 (legacy actions), 4.5 (slotted,
with the legacy proxy) and 5.0 (slotted only): a new Action per call, one
F-curve per channel, a key on every frame with the values given, the user's
own Action untouched key for key, and non-finite values refused."""


def test_channels_land_key_for_key(blender):
    info = blender("""
        import numpy as np
        from a2b_blender.anim.keys import ActionWriter, action_fcurves
        ob = bpy.data.objects.new("Target", None)
        bpy.context.scene.collection.objects.link(ob)
        # The user's own action, keyed by hand.
        ob.location = (1, 2, 3)
        ob.keyframe_insert("location", frame=1)
        ob.location = (4, 5, 6)
        ob.keyframe_insert("location", frame=10)
        mine = ob.animation_data.action
        mine_keys = [[tuple(k.co) for k in fc.keyframe_points] for fc in action_fcurves(mine)]

        frames = np.arange(1, 481, dtype=np.float32)
        writer = ActionWriter(ob, "take")
        for i in range(3):
            writer.add_channel("location", i, frames, np.sin(frames / (10 + i)), group="Object Transforms")
        second = ActionWriter(ob, "take")
        second.add_channel("location", 0, frames, frames * 0.5)
        action = writer.assign()
        scene = bpy.context.scene
        scene.frame_set(100)
        at_100 = list(ob.location)
        curves = action_fcurves(action)
        result({
            "names": [action.name, second.action.name, mine.name],
            "curves": len(curves),
            "keys": [len(fc.keyframe_points) for fc in curves],
            "first_last": [list(curves[0].keyframe_points[0].co), list(curves[0].keyframe_points[-1].co)],
            "at_100": at_100,
            "mine_same": mine_keys == [[tuple(k.co) for k in fc.keyframe_points] for fc in action_fcurves(mine)],
            "mine_kept": mine.use_fake_user,
            "slotted": writer.slot is not None,
            "version": bpy.app.version_string,
        })
    """)
    import math

    assert info["names"] == ["take", "take.001", info["names"][2]]
    assert info["curves"] == 3 and info["keys"] == [480, 480, 480]
    assert info["first_last"][0] == [1.0, math.sin(1 / 10)] or abs(info["first_last"][0][1] - math.sin(0.1)) < 1e-6
    assert abs(info["at_100"][0] - math.sin(100 / 10)) < 1e-5
    assert abs(info["at_100"][2] - math.sin(100 / 12)) < 1e-5
    assert info["mine_same"] and info["mine_kept"]
    assert info["slotted"] == (blender.name != "blender-3.4")


def test_non_finite_values_are_refused(blender):
    info = blender("""
        import numpy as np
        from a2b_blender.anim.keys import ActionWriter, NonFiniteKeys, action_fcurves
        ob = bpy.data.objects.new("Target", None)
        bpy.context.scene.collection.objects.link(ob)
        writer = ActionWriter(ob, "bad")
        values = np.zeros(10, np.float32)
        values[7] = np.nan
        try:
            writer.add_channel("location", 0, np.arange(1, 11), values)
            message = None
        except NonFiniteKeys as error:
            message = str(error)
        result({"message": message, "curves": len(action_fcurves(writer.action)), "assigned": ob.animation_data is not None})
    """)
    assert info["message"] == "location[0] has a non-finite value at frame 8; nothing was keyed"
    assert info["curves"] == 0 and not info["assigned"]
