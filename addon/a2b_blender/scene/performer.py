"""A performer in Blender from a rig file: the armature (Rigify metarig bone
names), the mannequin skinned to it, and the props, children of the
armature (the violin and bow are keyed by the bake with the core's solve:
scene/props.py). All geometry comes from the core
(_a2b.load_rig, _a2b.rig_meshes); this module only makes Blender data."""
import bpy
from mathutils import Matrix, Vector

from .props import ANIMATED

# Viewport/render colours of the rig's materials (linear RGB).
COLOURS = {
    "mannequin": (0.62, 0.50, 0.42, 1.0),
    "piano_black": (0.02, 0.02, 0.025, 1.0),
    "key_white": (0.85, 0.84, 0.80, 1.0),
    "key_black": (0.01, 0.01, 0.01, 1.0),
    "bench": (0.10, 0.05, 0.03, 1.0),
    "violin": (0.45, 0.18, 0.05, 1.0),
    "violin_dark": (0.05, 0.03, 0.02, 1.0),
    "bow": (0.20, 0.10, 0.05, 1.0),
    "bow_hair": (0.90, 0.88, 0.80, 1.0),
}


def _material(name):
    full = f"a2b {name}"
    material = bpy.data.materials.get(full)
    if material is None:
        material = bpy.data.materials.new(full)
        colour = COLOURS.get(name, (0.5, 0.5, 0.5, 1.0))
        material.diffuse_color = colour
        material.use_nodes = True
        bsdf = material.node_tree.nodes.get("Principled BSDF")
        if bsdf is not None:
            bsdf.inputs["Base Color"].default_value = colour
    return material


def _mesh(name, parts):
    """One mesh from {material: {positions, indices, joints}}: a material slot
    per part; returns (mesh, joints per vertex)."""
    import numpy as np

    positions, faces, materials, joints, slots = [], [], [], [], []
    offset = 0
    for slot, (material, part) in enumerate(sorted(parts.items())):
        positions.append(part["positions"])
        faces.append(part["indices"] + offset)
        materials.append(np.full(len(part["indices"]), slot, np.int32))
        joints.append(part["joints"])
        slots.append(material)
        offset += len(part["positions"])
    positions = np.concatenate(positions).astype(np.float32)
    faces = np.concatenate(faces).astype(np.int32)
    mesh = bpy.data.meshes.new(name)
    # from_pydata works the same in 3.4 and 5.0 (polygon sizes became implicit in 4.0).
    mesh.from_pydata(positions.tolist(), [], faces.tolist())
    mesh.polygons.foreach_set("material_index", np.concatenate(materials))
    mesh.update(calc_edges=True)
    for material in slots:
        mesh.materials.append(_material(material))
    return mesh, np.concatenate(joints)


def _link(context, obj, parent=None):
    context.scene.collection.objects.link(obj)
    if parent is not None:
        obj.parent = parent
    return obj


def _rest_basis(prop, armature_space_of):
    """A prop's transform before any bake, in the armature's frame: at its
    attachment point, its axis (Y) turned towards its aim point — where the
    first bake's keys will move it from."""
    attach = Vector(prop["attach"]["rest"])
    aim_info = prop["aim"]
    if "prop" in aim_info:  # a point of another prop, in that prop's frame
        aim = armature_space_of[aim_info["prop"]] @ Vector(aim_info["local"])
    else:
        aim = Vector(aim_info["rest"])
    turn = Vector((0.0, 1.0, 0.0)).rotation_difference(aim - attach)
    return Matrix.Translation(attach) @ turn.to_matrix().to_4x4()


def build_performer(context, a2b, rig_path, location=(0.0, 0.0, 0.0)):
    """Makes the performer of `rig_path` at `location`. Returns the armature."""
    rig = a2b.load_rig(rig_path)
    meshes = a2b.rig_meshes(rig_path)
    name = rig["name"]

    data = bpy.data.armatures.new(name)
    armature = _link(context, bpy.data.objects.new(name, data))
    armature.location = location
    armature["a2b_rig"] = rig["name"]
    armature["a2b_instrument"] = rig["instrument"]
    context.view_layer.objects.active = armature
    armature.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    edit = {}
    for bone in rig["bones"]:
        eb = data.edit_bones.new(bone["name"])
        eb.head, eb.tail, eb.roll = bone["head"], bone["tail"], bone["roll"]
        edit[bone["name"]] = eb
    for bone in rig["bones"]:
        if bone["parent"]:
            edit[bone["name"]].parent = edit[bone["parent"]]
            edit[bone["name"]].use_connect = False
    bpy.ops.object.mode_set(mode="OBJECT")
    for pose_bone in armature.pose.bones:
        pose_bone.rotation_mode = "QUATERNION"
    context.view_layer.update()

    # The mannequin: one vertex group per bone, rigid weights, an Armature modifier.
    mesh, joints = _mesh(f"{name} mannequin", meshes["mannequin"])
    body = _link(context, bpy.data.objects.new(f"{name} mannequin", mesh), parent=armature)
    bone_names = [b["name"] for b in rig["bones"]]
    for index, bone in enumerate(bone_names):
        members = [int(v) for v in (joints == index).nonzero()[0]]
        if members:
            body.vertex_groups.new(name=bone).add(members, 1.0, "REPLACE")
    modifier = body.modifiers.new("Armature", "ARMATURE")
    modifier.object = armature

    # The props: children of the armature. An animated one (violin, bow) is
    # keyed by the bake with the core's solve (scene/props.py), in the
    # armature's frame; no constraints (docs/guide-blender.md, "Props").
    rest = {}
    for prop in rig["props"]:
        mesh, _ = _mesh(f"{name} {prop['name']}", meshes[prop["name"]])
        obj = _link(context, bpy.data.objects.new(f"{name} {prop['name']}", mesh), parent=armature)
        obj["a2b_prop"] = prop["name"]
        if prop["animated"]:
            obj[ANIMATED] = True
            obj.rotation_mode = "QUATERNION"
            rest[prop["name"]] = _rest_basis(prop, rest)
            obj.matrix_basis = rest[prop["name"]]
    context.view_layer.update()
    armature.select_set(True)
    context.view_layer.objects.active = armature
    return armature
