// rig::propose_bone_map on the naming conventions it reads: each proposal is
// held to the map an animator would write by hand (Mixamo's: the shipped
// rigs/maps/mixamo.json), and every proposal reads back through parse_bone_map.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "rig/bone_map_proposal.h"
#include "rig/rig.h"

namespace {

using a2b::rig::BoneMap;

std::string root() {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/"));
}

// Every a2b bone the proposal leaves unmapped or maps elsewhere than `expected`.
std::string differences(const BoneMap& proposed, const std::map<std::string, std::string>& expected) {
  std::string out;
  for (const std::string& b : a2b::rig::mappable_bones()) {
    const auto want = expected.count(b) ? expected.at(b) : std::string();
    const std::string got = proposed.to_target.at(b);
    if (got != want) out += b + ": '" + got + "' (expected '" + want + "')\n";
  }
  return out;
}

void reads_back(const BoneMap& m) {
  const BoneMap back = a2b::rig::parse_bone_map(a2b::rig::bone_map_json(m), "proposal.json");
  EXPECT_EQ(back.to_target, m.to_target);
  EXPECT_EQ(back.target, m.target);
}

// Both sides of a side-less description: "{s}" becomes L/R in `left`/`right` spelling.
std::map<std::string, std::string> sided(const std::map<std::string, std::string>& generic, const std::string& left,
                                         const std::string& right) {
  std::map<std::string, std::string> out;
  for (const auto& [a2b_name, target] : generic) {
    if (a2b_name.find("{s}") == std::string::npos) {
      out[a2b_name] = target;
      continue;
    }
    for (const auto& [s, spelled] : {std::pair{std::string("L"), left}, std::pair{std::string("R"), right}}) {
      std::string a = a2b_name, t = target;
      a.replace(a.find("{s}"), 3, s);
      t.replace(t.find("{s}"), 3, spelled);
      out[a] = t;
    }
  }
  return out;
}

std::vector<std::string> targets_of(const std::map<std::string, std::string>& m) {
  std::vector<std::string> names;
  for (const auto& [a2b_name, target] : m) names.push_back(target);
  return names;
}

TEST(BoneMapProposal, MixamoNamesGiveTheShippedMixamoMap) {
  const BoneMap shipped = a2b::rig::load_bone_map(root() + "/rigs/maps/mixamo.json");
  for (const std::string prefix : {"mixamorig:", "mixamorig1:", ""}) {
    std::vector<std::string> names;
    std::map<std::string, std::string> expected;
    for (const auto& [a2b_name, target] : shipped.to_target)
      if (!target.empty()) names.push_back(prefix + target), expected[a2b_name] = prefix + target;
    for (const char* extra : {"HeadTop_End", "LeftHandIndex4", "RightHandThumb4", "LeftToeBase", "LeftToe_End"})
      names.push_back(prefix + extra);
    const BoneMap proposed = a2b::rig::propose_bone_map(names, {}, "mixamo");
    EXPECT_EQ(differences(proposed, expected), "") << prefix;
    reads_back(proposed);
  }
}

TEST(BoneMapProposal, MetarigNamesMapToThemselves) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(root() + "/rigs/pianist.json");
  std::vector<std::string> names;
  std::map<std::string, std::string> expected;
  for (const auto& b : rig.bones) names.push_back(b.name), expected[b.name] = b.name;
  const BoneMap proposed = a2b::rig::propose_bone_map(names, {}, "a2b");
  for (const std::string& b : a2b::rig::mappable_bones()) EXPECT_EQ(proposed.to_target.at(b), b);
  reads_back(proposed);
}

TEST(BoneMapProposal, UnrealMannequin) {
  const auto expected = sided({{"spine", "pelvis"}, {"spine.001", "spine_01"}, {"spine.002", "spine_03"},
                               {"spine.003", "spine_05"}, {"spine.004", "neck_01"}, {"spine.005", "neck_02"},
                               {"spine.006", "head"}, {"shoulder.{s}", "clavicle_{s}"}, {"upper_arm.{s}", "upperarm_{s}"},
                               {"forearm.{s}", "lowerarm_{s}"}, {"hand.{s}", "hand_{s}"}, {"thumb.01.{s}", "thumb_01_{s}"},
                               {"thumb.02.{s}", "thumb_02_{s}"}, {"thumb.03.{s}", "thumb_03_{s}"},
                               {"f_index.01.{s}", "index_01_{s}"}, {"f_index.02.{s}", "index_02_{s}"},
                               {"f_index.03.{s}", "index_03_{s}"}, {"f_middle.01.{s}", "middle_01_{s}"},
                               {"f_middle.02.{s}", "middle_02_{s}"}, {"f_middle.03.{s}", "middle_03_{s}"},
                               {"f_ring.01.{s}", "ring_01_{s}"}, {"f_ring.02.{s}", "ring_02_{s}"},
                               {"f_ring.03.{s}", "ring_03_{s}"}, {"f_pinky.01.{s}", "pinky_01_{s}"},
                               {"f_pinky.02.{s}", "pinky_02_{s}"}, {"f_pinky.03.{s}", "pinky_03_{s}"},
                               {"thigh.{s}", "thigh_{s}"}, {"shin.{s}", "calf_{s}"}, {"foot.{s}", "foot_{s}"}},
                              "l", "r");
  std::vector<std::string> names = targets_of(expected);
  for (const char* extra : {"root", "spine_02", "spine_04", "upperarm_twist_01_l", "lowerarm_twist_01_r",
                            "index_metacarpal_l", "pinky_metacarpal_r", "ik_hand_root", "ik_hand_l", "ik_foot_r",
                            "ball_l", "thigh_twist_01_l", "calf_twist_02_r"})
    names.push_back(extra);
  const BoneMap proposed = a2b::rig::propose_bone_map(names, {}, "unreal");
  EXPECT_EQ(differences(proposed, expected), "");
  reads_back(proposed);
}

TEST(BoneMapProposal, CharacterCreatorWithItsHierarchy) {
  auto expected = sided({{"spine", "CC_Base_Hip"}, {"spine.001", "CC_Base_Waist"}, {"spine.002", "CC_Base_Spine01"},
                         {"spine.003", "CC_Base_Spine02"}, {"spine.004", "CC_Base_NeckTwist01"},
                         {"spine.005", "CC_Base_NeckTwist02"}, {"spine.006", "CC_Base_Head"},
                         {"shoulder.{s}", "CC_Base_{s}_Clavicle"}, {"upper_arm.{s}", "CC_Base_{s}_Upperarm"},
                         {"forearm.{s}", "CC_Base_{s}_Forearm"}, {"hand.{s}", "CC_Base_{s}_Hand"},
                         {"thumb.01.{s}", "CC_Base_{s}_Thumb1"}, {"f_index.01.{s}", "CC_Base_{s}_Index1"},
                         {"f_pinky.03.{s}", "CC_Base_{s}_Pinky3"}, {"thigh.{s}", "CC_Base_{s}_Thigh"},
                         {"shin.{s}", "CC_Base_{s}_Calf"}, {"foot.{s}", "CC_Base_{s}_Foot"}},
                        "L", "R");
  // Hip above Pelvis (the thighs' parent) and Waist (the spine's first bone): the hips are Hip.
  std::map<std::string, std::string> parent = {
      {"CC_Base_BoneRoot", ""}, {"CC_Base_Hip", "CC_Base_BoneRoot"}, {"CC_Base_Pelvis", "CC_Base_Hip"},
      {"CC_Base_Waist", "CC_Base_Hip"}, {"CC_Base_Spine01", "CC_Base_Waist"}, {"CC_Base_Spine02", "CC_Base_Spine01"},
      {"CC_Base_NeckTwist01", "CC_Base_Spine02"}, {"CC_Base_NeckTwist02", "CC_Base_NeckTwist01"},
      {"CC_Base_Head", "CC_Base_NeckTwist02"}};
  for (const char* s : {"L", "R"}) {
    const std::string p = std::string("CC_Base_") + s + "_";
    parent[p + "Thigh"] = "CC_Base_Pelvis";
    parent[p + "Calf"] = p + "Thigh";
    parent[p + "Foot"] = p + "Calf";
    parent[p + "Clavicle"] = "CC_Base_Spine02";
    parent[p + "Upperarm"] = p + "Clavicle";
    parent[p + "UpperarmTwist01"] = p + "Upperarm";
    parent[p + "Forearm"] = p + "Upperarm";
    parent[p + "Hand"] = p + "Forearm";
    parent[p + "Thumb1"] = p + "Hand";
    parent[p + "Index1"] = p + "Hand";
    parent[p + "Pinky1"] = p + "Hand";
    parent[p + "Pinky2"] = p + "Pinky1";
    parent[p + "Pinky3"] = p + "Pinky2";
    expected[std::string("f_pinky.01.") + s] = p + "Pinky1";
    expected[std::string("f_pinky.02.") + s] = p + "Pinky2";
  }
  std::vector<std::string> names, parents;
  for (const auto& [n, p] : parent) names.push_back(n), parents.push_back(p);
  const BoneMap proposed = a2b::rig::propose_bone_map(names, parents, "cc");
  EXPECT_EQ(differences(proposed, expected), "");
  reads_back(proposed);
}

TEST(BoneMapProposal, VrmNames) {
  const auto expected = sided({{"spine", "J_Bip_C_Hips"}, {"spine.001", "J_Bip_C_Spine"}, {"spine.002", "J_Bip_C_Chest"},
                               {"spine.003", "J_Bip_C_UpperChest"}, {"spine.004", "J_Bip_C_Neck"},
                               {"spine.006", "J_Bip_C_Head"}, {"shoulder.{s}", "J_Bip_{s}_Shoulder"},
                               {"upper_arm.{s}", "J_Bip_{s}_UpperArm"}, {"forearm.{s}", "J_Bip_{s}_LowerArm"},
                               {"hand.{s}", "J_Bip_{s}_Hand"}, {"thumb.01.{s}", "J_Bip_{s}_Thumb1"},
                               {"thumb.02.{s}", "J_Bip_{s}_Thumb2"}, {"thumb.03.{s}", "J_Bip_{s}_Thumb3"},
                               {"f_pinky.01.{s}", "J_Bip_{s}_Little1"}, {"f_pinky.02.{s}", "J_Bip_{s}_Little2"},
                               {"f_pinky.03.{s}", "J_Bip_{s}_Little3"}, {"f_index.01.{s}", "J_Bip_{s}_Index1"},
                               {"thigh.{s}", "J_Bip_{s}_UpperLeg"}, {"shin.{s}", "J_Bip_{s}_LowerLeg"},
                               {"foot.{s}", "J_Bip_{s}_Foot"}},
                              "L", "R");
  std::vector<std::string> names = targets_of(expected);
  names.push_back("J_Bip_L_ToeBase");
  const BoneMap proposed = a2b::rig::propose_bone_map(names, {}, "vrm");
  EXPECT_EQ(differences(proposed, expected), "");
  // VRM 1.0's humanoid names, with its thumb metacarpal first.
  const BoneMap vrm1 = a2b::rig::propose_bone_map(
      {"hips", "spine", "chest", "upperChest", "neck", "head", "leftUpperArm", "leftLowerArm", "leftHand",
       "leftThumbDistal", "leftThumbMetacarpal", "leftThumbProximal", "leftIndexProximal", "leftIndexIntermediate",
       "leftIndexDistal", "rightUpperArm", "rightShoulder"},
      {}, "vrm1");
  EXPECT_EQ(vrm1.to_target.at("upper_arm.L"), "leftUpperArm");
  EXPECT_EQ(vrm1.to_target.at("forearm.L"), "leftLowerArm");
  EXPECT_EQ(vrm1.to_target.at("thumb.01.L"), "leftThumbMetacarpal");
  EXPECT_EQ(vrm1.to_target.at("thumb.02.L"), "leftThumbProximal");
  EXPECT_EQ(vrm1.to_target.at("thumb.03.L"), "leftThumbDistal");
  EXPECT_EQ(vrm1.to_target.at("f_index.02.L"), "leftIndexIntermediate");
  EXPECT_EQ(vrm1.to_target.at("shoulder.R"), "rightShoulder");
  EXPECT_EQ(vrm1.to_target.at("spine.003"), "upperChest");
  reads_back(vrm1);
}

TEST(BoneMapProposal, AssimpHumanWithItsHierarchy) {
  // BCN_Epileptic.X of Debian's assimp-testmodels: a mitten hand (one finger
  // chain, two thumb bones), hips and thighs named "Pelvis" and "Hip", no head
  // bone (the last neck bone carries the face).
  std::map<std::string, std::string> parent = {
      {"B_Root_Pelvis_L", ""}, {"B_LowerPelvis", "B_Root_Pelvis_L"}, {"B_Root_Pelvis_T", "B_Root_Pelvis_L"},
      {"B_Spine1", "B_Root_Pelvis_T"}, {"B_Spine2", "B_Spine1"}, {"B_Spine3", "B_Spine2"}, {"B_Spine4", "B_Spine3"},
      {"B_Root_Neck_T", "B_Spine4"}, {"B_Root_Neck_H", "B_Root_Neck_T"}, {"B_Neck", "B_Root_Neck_H"},
      {"B_Jaw", "B_Neck"}, {"B_Eye_Left", "B_Neck"}, {"B_EyeBrow_Right", "B_Neck"}, {"B_PTail1", "B_Neck"}};
  std::map<std::string, std::string> expected = {
      {"spine", "B_Root_Pelvis_L"}, {"spine.001", "B_Spine1"}, {"spine.002", "B_Spine3"}, {"spine.003", "B_Spine4"},
      {"spine.004", "B_Root_Neck_T"}, {"spine.005", "B_Root_Neck_H"}, {"spine.006", "B_Neck"}};
  for (const auto& [s, word] : {std::pair{std::string("L"), std::string("Left")}, std::pair{std::string("R"), std::string("Right")}}) {
    auto n = [&](const std::string& stem) { return "B_" + stem + "_" + word; };
    parent[n("Hip")] = "B_LowerPelvis";
    parent[n("Knee")] = n("Hip");
    parent[n("Ankle")] = n("Knee");
    parent[n("Toe")] = n("Ankle");
    parent[n("Clavicle")] = "B_Spine4";
    parent[n("UpperArm")] = n("Clavicle");
    parent[n("ForeArm")] = n("UpperArm");
    parent[n("Hand")] = n("ForeArm");
    parent[n("Finger1")] = n("Hand");
    parent[n("Finger2")] = n("Finger1");
    parent[n("Finger3")] = n("Finger2");
    parent[n("Thumb1")] = n("Hand");
    parent[n("Thumb2")] = n("Thumb1");
    parent[n("MouthCorner")] = "B_Neck";
    const std::map<std::string, std::string> limb = {
        {"thigh", "Hip"}, {"shin", "Knee"}, {"foot", "Ankle"}, {"shoulder", "Clavicle"}, {"upper_arm", "UpperArm"},
        {"forearm", "ForeArm"}, {"hand", "Hand"}, {"f_middle.01", "Finger1"}, {"f_middle.02", "Finger2"},
        {"f_middle.03", "Finger3"}, {"thumb.01", "Thumb1"}, {"thumb.02", "Thumb2"}};
    for (const auto& [a, t] : limb) expected[a + "." + s] = n(t);
  }
  std::vector<std::string> names, parents;
  for (const auto& [n, p] : parent) names.push_back(n), parents.push_back(p);
  const BoneMap proposed = a2b::rig::propose_bone_map(names, parents, "BCN_Epileptic");
  EXPECT_EQ(differences(proposed, expected), "");
  reads_back(proposed);
}

TEST(BoneMapProposal, GeneratedRigifyGetsItsFkControls) {
  std::vector<std::string> names = {"root", "torso", "hips", "chest", "spine_fk", "spine_fk.001", "spine_fk.002",
                                    "spine_fk.003", "neck", "head", "ORG-spine", "DEF-spine", "MCH-spine"};
  std::map<std::string, std::string> expected = {{"spine", "spine_fk"}, {"spine.001", "spine_fk.001"},
                                                 {"spine.002", "spine_fk.002"}, {"spine.003", "spine_fk.003"},
                                                 {"spine.004", "neck"}, {"spine.006", "head"}};
  for (const std::string s : {".L", ".R"}) {
    for (const std::string limb : {"upper_arm", "forearm", "hand", "thigh", "shin", "foot"}) {
      names.push_back(limb + "_fk" + s);
      names.push_back(limb + "_ik" + s);
      names.push_back("DEF-" + limb + s);
      expected[limb + s] = limb + "_fk" + s;
    }
    names.push_back("shoulder" + s);
    expected["shoulder" + s] = "shoulder" + s;
    for (const std::string f : {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"}) {
      names.push_back(f + ".01_master" + s);
      for (const std::string j : {".01", ".02", ".03"}) {
        names.push_back(f + j + s);
        names.push_back("DEF-" + f + j + s);
        expected[f + j + s] = f + j + s;
      }
    }
  }
  const BoneMap proposed = a2b::rig::propose_bone_map(names, {}, "rigify");
  EXPECT_EQ(differences(proposed, expected), "");
  reads_back(proposed);
}

TEST(BoneMapProposal, NamesThatSayNothingMapNothing) {
  const BoneMap proposed = a2b::rig::propose_bone_map({"Bone", "Bone.001", "Cube", "root"}, {}, "nothing");
  for (const std::string& b : a2b::rig::mappable_bones()) EXPECT_EQ(proposed.to_target.at(b), "") << b;
}

}  // namespace
