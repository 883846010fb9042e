// native/rig: the loader refuses rigs a bake cannot use with one sentence that
// names the file and the bone or field, and the bone maps cover every bone the
// bake animates, found through the loader's own lookup whatever the prefix.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "export/gltf.h"
#include "rig/rig.h"

namespace {

using nlohmann::json;

std::string root() {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/"));
}

json rig_json(const std::string& name) {
  std::ifstream in(root() + "/rigs/" + name + ".json");
  return json::parse(in);
}

// The message of the RigError that parsing `j` throws ("" when none is thrown).
std::string rig_error(const json& j, const std::string& path = "edited/pianist.json") {
  try {
    a2b::rig::parse_rig(j.dump(), path);
  } catch (const a2b::RigError& e) {
    return e.what();
  }
  return "";
}

json& bone(json& j, const std::string& name) {
  for (json& b : j["bones"])
    if (b["name"] == name) return b;
  throw std::runtime_error("no bone " + name);
}

TEST(RigLoader, ShippedRigsLoadWithFingerLimits) {
  for (const char* name : {"pianist", "violinist"}) {
    const a2b::rig::Rig rig = a2b::rig::load_rig(root() + "/rigs/" + name + ".json");
    for (const std::string& b : a2b::rig::required_bones()) EXPECT_GE(rig.find(b), 0) << name << " " << b;
    const a2b::rig::Bone& pip = rig.bones[rig.bone("f_middle.02.L")];
    EXPECT_TRUE(pip.hinge);
    EXPECT_NEAR(pip.flex_min * 180 / M_PI, -10, 1e-9);
    EXPECT_NEAR(pip.flex_max * 180 / M_PI, 115, 1e-9);
    EXPECT_FALSE(rig.bones[rig.bone("thumb.02.L")].hinge);
  }
}

// The keyboard as a piano's: the black keys at the back (the white keys'
// front 55 mm free of them), and surface_height the top of the key box under
// a point, on a grid over the whole keyboard, both directions of rise.
TEST(Keyboard, BlackKeysAtTheBackAndTheSurfaceIsTheKeyUnderIt) {
  for (int direction : {1, -1}) {
    a2b::rig::Keyboard kb;
    kb.direction = direction;
    kb.origin = a2b::rig::Vec3(0.3, -0.4, 0.64);
    const auto keys = kb.layout();
    int black = 0;
    for (const auto& k : keys) {
      if (!k.black) continue;
      ++black;
      EXPECT_NEAR(k.centre.y() - k.size.y() / 2, kb.y_back(), 1e-12);
      EXPECT_NEAR(kb.y_front() - (k.centre.y() + k.size.y() / 2), kb.white_length - kb.black_length, 1e-12);
      EXPECT_NEAR(kb.top_of(k.midi), k.centre.z() + k.size.z() / 2, 1e-12);
    }
    EXPECT_EQ(black, 36);
    int on_black = 0;
    for (double x = kb.x_min(); x <= kb.x_max(); x += 0.0007)
      for (double y = kb.y_back() + 0.001; y < kb.y_front(); y += 0.01) {
        double expected = kb.origin.z();
        for (const auto& k : keys)
          if (k.black && std::fabs(x - k.centre.x()) < k.size.x() / 2 - 1e-9 && std::fabs(y - k.centre.y()) < k.size.y() / 2 - 1e-9)
            expected = k.centre.z() + k.size.z() / 2;
        on_black += expected > kb.origin.z();
        ASSERT_NEAR(kb.surface_height(x, y), expected, 1e-12) << "direction " << direction << " x " << x << " y " << y;
      }
    EXPECT_GT(on_black, 1000);
  }
}

TEST(RigLoader, MissingBoneTheBakeNeedsNamesFileAndBone) {
  json j = rig_json("pianist");
  json kept = json::array();
  for (const json& b : j["bones"])
    if (b["name"] != "f_ring.03.L") kept.push_back(b);
  j["bones"] = kept;
  const std::string msg = rig_error(j);
  EXPECT_NE(msg.find("edited/pianist.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'f_ring.03.L'"), std::string::npos) << msg;
}

TEST(RigLoader, CyclicOrUnknownParentIsRefused) {
  json j = rig_json("pianist");
  bone(j, "spine")["parent"] = "spine.003";  // spine → spine.003 → … → spine: a cycle
  std::string msg = rig_error(j);
  EXPECT_NE(msg.find("edited/pianist.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bone 'spine'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'spine.003'"), std::string::npos) << msg;
  j = rig_json("pianist");
  bone(j, "hand.L")["parent"] = "hand.L";  // its own parent
  msg = rig_error(j);
  EXPECT_NE(msg.find("bone 'hand.L'"), std::string::npos) << msg;
  j = rig_json("pianist");
  bone(j, "hand.L")["parent"] = "no_such_bone";
  msg = rig_error(j);
  EXPECT_NE(msg.find("'no_such_bone'"), std::string::npos) << msg;
}

TEST(RigLoader, BadJsonAndBadFieldsAreRefused) {
  try {
    a2b::rig::parse_rig("{\"format\": \"a2b-rig\", \"bones\": [", "broken.json");
    ADD_FAILURE() << "no error";
  } catch (const a2b::RigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: not valid JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW(a2b::rig::load_rig("/nonexistent/rig.json"), a2b::RigError);
  json j = rig_json("pianist");
  j["limits"]["f_index.02.L"]["flex"] = {90, 10};
  std::string msg = rig_error(j);
  EXPECT_NE(msg.find("'f_index.02.L'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("flex"), std::string::npos) << msg;
  j = rig_json("pianist");
  bone(j, "forearm.R")["tail"] = bone(j, "forearm.R")["head"];
  msg = rig_error(j);
  EXPECT_NE(msg.find("'forearm.R' has length 0"), std::string::npos) << msg;
  j = rig_json("pianist");
  j["keypoints"].erase(j["keypoints"].begin());
  EXPECT_NE(rig_error(j).find("50 keypoints"), std::string::npos);
  j = rig_json("pianist");
  j["keyboard"]["key_travel"] = 0.05;  // deeper than a white key is tall
  EXPECT_NE(rig_error(j).find("keyboard.key_travel"), std::string::npos) << rig_error(j);
  j = rig_json("pianist");
  j["keyboard"]["lowest_midi"] = 22;  // A#0
  EXPECT_NE(rig_error(j).find("keyboard.lowest_midi 22 is a black key"), std::string::npos) << rig_error(j);
}

TEST(BoneMaps, CompleteForEveryAnimatedBone) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(root() + "/rigs/pianist.json");
  for (const char* map : {"mixamo", "rigify"}) {
    const a2b::rig::BoneMap m = a2b::rig::load_bone_map(root() + "/rigs/maps/" + map + ".json");
    int mapped = 0;
    for (int b : a2b::exporter::animated_bones(rig)) {
      const std::string& name = rig.bones[b].name;
      ASSERT_TRUE(m.to_target.count(name)) << map << " has no entry for " << name;
      const std::string& t = m.to_target.at(name);
      // Mixamo has no second neck bone: spine.005 alone may be unmapped.
      if (t.empty()) {
        EXPECT_TRUE(std::string(map) == "mixamo" && name == "spine.005") << map << " leaves " << name << " unmapped";
        continue;
      }
      ++mapped;
      if (std::string(map) == "rigify") {
        EXPECT_EQ(t, "DEF-" + name);
      }
      EXPECT_EQ(m.source_of(t), name) << map << " " << t;
    }
    std::printf("%s: %d of %zu animated bones mapped\n", map, mapped, a2b::exporter::animated_bones(rig).size());
  }
}

TEST(BoneMaps, MixamoPrefixesThroughTheLoadersLookup) {
  const a2b::rig::BoneMap m = a2b::rig::load_bone_map(root() + "/rigs/maps/mixamo.json");
  for (const std::string prefix : {"", "mixamorig:", "mixamorig1:", "mixamorig_"}) {
    std::vector<std::string> target;  // a target rig's own bone names
    for (const auto& [src, dst] : m.to_target)
      if (!dst.empty()) target.push_back(prefix + dst);
    for (const auto& [src, dst] : m.to_target) {
      if (dst.empty()) {
        EXPECT_EQ(m.find_target(src, target), "") << src;
        continue;
      }
      EXPECT_EQ(m.find_target(src, target), prefix + dst) << prefix << " " << src;
      EXPECT_EQ(m.source_of(prefix + dst), src) << prefix << " " << dst;
    }
  }
  EXPECT_EQ(m.source_of("mixamorig1:LeftArm"), "upper_arm.L");
  EXPECT_EQ(m.source_of("mixamorig:LeftHandIndex2"), "f_index.02.L");
  EXPECT_EQ(m.source_of("LeftHandIndex2"), "f_index.02.L");
  EXPECT_EQ(m.source_of("otherrig:LeftArm"), "");  // an unknown prefix is not stripped
  EXPECT_EQ(m.find_target("upper_arm.L", {"Hips", "Spine"}), "");  // the target rig lacks it
}

TEST(BoneMaps, IncompleteMapIsRefused) {
  const std::string path = ::testing::TempDir() + "/a2b_partial_map.json";
  {
    std::ofstream out(path);
    out << R"({"format": "a2b-bone-map", "target": "x", "bones": {"spine": "Hips"}})";
  }
  try {
    a2b::rig::load_bone_map(path);
    ADD_FAILURE() << "no error";
  } catch (const a2b::RigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not say where bone"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
