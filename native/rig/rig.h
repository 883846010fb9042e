// Performer rigs and bone maps, read from rigs/*.json (schema: rigs/README.md).
// A rig is data: a skeleton with Rigify human-metarig bone names in metres and
// Blender axes (Z up, the performer faces −Y), which keypoint sits on which bone,
// joint limits, the palm rule of each hand, a mannequin made of shapes per bone,
// and the instrument props with their attachment and look-at points. The bone
// rest frames follow Blender's own rule (vec_roll_to_mat3: the bone's Y axis from
// head to tail, the smallest rotation from +Y, then the roll), so a pose
// rotation here is a Blender pose bone's rotation_quaternion.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace a2b::rig {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

struct Bone {
  std::string name;
  int parent = -1;    // index into Rig::bones, parents before children
  Vec3 head, tail;    // rest, armature space
  double roll = 0;    // radians
  Quat rest;          // rest orientation in armature space (Blender's bone matrix)
  Quat local_rest;    // rest orientation relative to the parent's rest frame
  Vec3 local_head;    // the head in the parent's rest frame (armature space for a root)
  double length = 0;
  double max_swing = M_PI, max_twist = M_PI;  // joint limits (radians) of the pose rotation
  // Hinge joints (fingers): the flexion range, measured from the parent bone's
  // direction about the bone's hinge (positive toward the palm), and the largest
  // spread out of the hinge's plane. Radians; `hinge` is false when the rig sets none.
  bool hinge = false;
  double flex_min = -M_PI, flex_max = M_PI, max_spread = M_PI / 2;
};

// A point carried by a bone: given in armature rest space, kept in the bone's frame.
struct BonePoint {
  int bone = -1;
  Vec3 local = Vec3::Zero();  // in the bone's rest frame, relative to its head
};

// A mesh part: a tapered capsule along a bone, an ellipsoid, a box, a cylinder,
// or the 88 keys of the keyboard. Coordinates are armature rest space for the
// mannequin and static props, the prop's own frame for animated props.
struct Shape {
  enum Kind { Capsule, Ellipsoid, Box, Cylinder, Keys } kind = Box;
  int bone = -1;               // mannequin shapes: the bone they are skinned to
  Vec3 a = Vec3::Zero();       // capsule/cylinder: from; ellipsoid/box: centre
  Vec3 b = Vec3::Zero();       // capsule/cylinder: to; ellipsoid: radii; box: size
  double r0 = 0, r1 = 0;       // capsule radii at head and tail; cylinder radius
  std::string material, material2;  // Keys: white keys, black keys
};

struct Keyboard {
  int keys = 88, lowest_midi = 21;
  double white_width = 0.0235, white_length = 0.150, white_height = 0.022;
  double black_width = 0.0137, black_length = 0.095, black_height = 0.012;
  double key_travel = 0.010;     // how far a key goes down when pressed
  Vec3 origin = Vec3::Zero();   // front-top corner of the lowest key, on its outer side
  // The keys rise in pitch along +X (1) or −X (−1). A performer facing −Y has
  // their left at +X, where a piano's bass is: −1.
  int direction = 1;
  double wrist_height = 0.09;   // the wrists' height over the key tops at rest
  struct Key {
    int midi;
    bool black;
    Vec3 centre, size;  // of the key's box (top at origin.z for white keys)
  };
  std::vector<Key> layout() const;  // 88 keys, standard widths
  // The top of the key under (x, y): a black key's (black_height above the
  // white tops) where one is, else the white keys' (origin.z).
  double surface_height(double x, double y) const;
  double top_of(int midi) const;  // the top of key `midi` (white or black)
  double x_min() const;             // the keyboard's extent along X
  double x_max() const;
  double width() const;             // along X, white keys only
  double y_front() const { return origin.y(); }
  double y_back() const { return origin.y() - white_length; }
};

struct Prop {
  std::string name;
  bool animated = false;
  std::vector<Shape> shapes;
  std::map<std::string, Vec3> points;  // in the prop's frame
  // Animated props: the prop's origin sits on `attach`, its `axis` looks at the
  // aim point (a bone point, or a point of an earlier prop), its `up` as close
  // as it can to `up_hint` (a direction carried by a bone).
  BonePoint attach;
  BonePoint aim_bone;
  int aim_prop = -1;
  std::string aim_prop_point;
  Vec3 axis = Vec3::UnitY(), up = Vec3::UnitZ();
  int up_bone = -1;
  Vec3 up_local = Vec3::UnitZ();  // up hint in the up bone's rest frame
};

struct Keypoint {
  std::string name;
  BonePoint at;
};

struct Hand {
  int hand = -1;
  Vec3 palm_hint = -Vec3::UnitZ();  // armature space: the side the palm should face (the palm rule)
  Vec3 palm_normal_local;           // out of the palm, in the hand's rest frame
};

struct Rig {
  std::string path, name, instrument;
  std::vector<Bone> bones;
  std::map<std::string, int> index;
  std::array<Keypoint, 50> keypoints;
  std::map<std::string, BonePoint> points;
  std::array<Hand, 2> hands;  // 0 = right (.R), 1 = left (.L), as in the keypoint order
  std::vector<Shape> mesh;
  std::vector<Prop> props;
  std::optional<Keyboard> keyboard;

  int bone(const std::string& name) const;  // throws RigError naming the file
  int find(const std::string& name) const;  // −1 when absent
  int prop(const std::string& name) const;  // −1 when absent
  Vec3 rest_point(const BonePoint& p) const;
};

// Reads and checks a rig file; throws RigError with one sentence naming the file
// and the bone or field that is wrong, or the limit (common/limits.h) it exceeds.
Rig load_rig(const std::string& path);
// The same from JSON text; `path` names it in messages.
Rig parse_rig(const std::string& json_text, const std::string& path);

// The bone names every a2b rig has (the bake needs all of them).
const std::vector<std::string>& required_bones();

// A bone map: a2b bone name → the target rig's bone name (empty when the target
// has no such bone). Target names are matched without any of `prefixes`.
struct BoneMap {
  std::string path, target;
  std::vector<std::string> prefixes;
  std::map<std::string, std::string> to_target;

  std::string strip(const std::string& target_name) const;
  // The a2b bone a target bone drives, or "" when none: source_of("mixamorig1:LeftArm") == "upper_arm.L".
  std::string source_of(const std::string& target_name) const;
  // The target rig's bone that a2b bone `a2b_name` drives, found among `target_bones`
  // (the target rig's own names, prefixed or not); "" when the map or the rig has none.
  std::string find_target(const std::string& a2b_name, const std::vector<std::string>& target_bones) const;
};
BoneMap load_bone_map(const std::string& path);
// The same from JSON text; `path` names it in messages.
BoneMap parse_bone_map(const std::string& json_text, const std::string& path);

// Blender's bone rest orientation from head, tail and roll (vec_roll_to_mat3).
Quat bone_rest_orientation(const Vec3& head, const Vec3& tail, double roll);

}  // namespace a2b::rig
