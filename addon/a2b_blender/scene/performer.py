"""A performer in Blender from a rig file: the armature (Rigify metarig bone
names), the mannequin skinned to it, the props, and the look-at constraints
of DESIGN.md — the violin carried by the head (Child Of a socket on the head
bone) and aimed at the left hand (Damped Track), the bow carried by the right
hand and aimed at the violin's bridge. All geometry comes from the core
(_a2b.load_rig, _a2b.rig_meshes); this module only makes Blender data."""
import bpy
from mathutils import Matrix, Vector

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


def _empty(context, name, size=0.03):
    empty = bpy.data.objects.new(name, None)
    empty.empty_display_type = "PLAIN_AXES"
    empty.empty_display_size = size
    return _link(context, empty)


def _parent_to_bone(obj, armature, bone, world):
    """Parents obj to a bone keeping `world` as its rest transform."""
    obj.parent = armature
    obj.parent_type = "BONE"
    obj.parent_bone = bone
    # A bone child sits at the bone's tail, in the bone's frame.
    pose_bone = armature.data.bones[bone]
    bone_world = armature.matrix_world @ pose_bone.matrix_local
    tail = bone_world @ Matrix.Translation((0.0, pose_bone.length, 0.0))
    obj.matrix_parent_inverse = Matrix.Identity(4)
    obj.matrix_basis = tail.inverted() @ world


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

    props = {}
    for prop in rig["props"]:
        mesh, _ = _mesh(f"{name} {prop['name']}", meshes[prop["name"]])
        obj = _link(context, bpy.data.objects.new(f"{name} {prop['name']}", mesh))
        obj["a2b_prop"] = prop["name"]
        props[prop["name"]] = (obj, prop)
        if not prop["animated"]:
            obj.parent = armature
    context.view_layer.update()

    # Look-at props: a socket on the carrying bone, an aim target, constraints.
    for prop_name, (obj, prop) in props.items():
        if not prop["animated"]:
            continue
        attach_world = armature.matrix_world @ Matrix.Translation(Vector(prop["attach"]["rest"]))
        socket = _empty(context, f"{name} {prop_name} socket")
        _parent_to_bone(socket, armature, prop["attach"]["bone"], attach_world)
        aim = _empty(context, f"{name} {prop_name} aim")
        aim_info = prop["aim"]
        if "prop" in aim_info:  # a point of another prop, in that prop's frame
            carrier = props[aim_info["prop"]][0]
            aim.parent = carrier
            aim.location = aim_info["local"]
        else:
            _parent_to_bone(aim, armature, aim_info["bone"], armature.matrix_world @ Matrix.Translation(Vector(aim_info["rest"])))
        context.view_layer.update()
        obj.matrix_world = attach_world
        child_of = obj.constraints.new("CHILD_OF")
        child_of.name = "a2b carried"
        child_of.target = socket
        child_of.inverse_matrix = socket.matrix_world.inverted()
        track = obj.constraints.new("DAMPED_TRACK")
        track.name = "a2b aimed"
        track.target = aim
        track.track_axis = "TRACK_Y"
        context.view_layer.update()
    armature.select_set(True)
    context.view_layer.objects.active = armature
    return armature
