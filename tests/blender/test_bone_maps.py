"""The add-on matches bones through the core's rig::BoneMap (issue 14): on a
rig whose names the old Python copy would have matched differently (both
'LeftArm' and 'mixamorig:LeftArm', prefixed first), the add-on's
resolve_bones gives, for every a2b bone, exactly what _a2b.BoneMap.find_target
gives over the armature's own bone order, in every Blender of the matrix."""
import textwrap


def test_addon_matches_bones_as_the_core_does(blender):
    info = blender(textwrap.dedent("""
        import a2b_blender
        a2b_blender.register()
        from a2b_blender.core import native, paths
        from a2b_blender.scene import bake, bone_maps
        a2b = native.load()
        mixamo = bone_maps.shipped(a2b, "mixamo")
        data = bpy.data.armatures.new("doubled")
        rig = bpy.data.objects.new("doubled", data)
        bpy.context.scene.collection.objects.link(rig)
        bpy.context.view_layer.objects.active = rig
        bpy.ops.object.mode_set(mode="EDIT")
        names = []
        for i, (a2b_bone, target) in enumerate(sorted(mixamo.bones.items())):
            if target is None:
                continue
            spellings = ["mixamorig:" + target, target] if a2b_bone.endswith(".L") else ["mixamorig1:" + target]
            for name in spellings:
                bone = data.edit_bones.new(name)
                bone.head, bone.tail = (0.1 * i, 0.0, 0.0), (0.1 * i, 0.0, 0.1)
                names.append(name)
        bpy.ops.object.mode_set(mode="OBJECT")
        wanted = [b for b, t in mixamo.bones.items() if t is not None]
        resolved = bake.resolve_bones(rig, wanted, mixamo)
        core = {b: mixamo.find_target(b, rig.pose.bones.keys()) for b in wanted}
        result({"resolved": resolved, "core": core, "order": rig.pose.bones.keys() == names,
                "unmapped": bake.resolve_bones(rig, ["spine.005"], mixamo)})
    """))
    assert info["order"], "the armature's bone order is the order the bones were made in"
    assert info["resolved"] == info["core"]
    assert info["resolved"]["upper_arm.L"] == "mixamorig:LeftArm"  # the old Python copy said "LeftArm"
    assert info["resolved"]["upper_arm.R"] == "mixamorig1:RightArm"
    assert info["unmapped"] == {}
