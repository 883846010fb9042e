// A bone map proposed from a rig's bone names (see bone_map_proposal.h).
// Each name is cut into lower-case words ("mixamorig:LeftHandIndex1" →
// mixamorig left hand index 1), its side and segment number taken out, and
// what is left named by the words animators' tools use for each bone.
#include "rig/bone_map_proposal.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

namespace a2b::rig {
namespace {

// What one target bone name says: which a2b bone kind ("upper_arm", "f_index",
// "spine" for the torso chain, "hips" …), the side ('L', 'R' or 0 for the
// middle), and the segment number (−1 when the name has none).
struct Reading {
  std::string kind;
  char side = 0;
  int number = -1;
};

// Words that say nothing about the bone: rig namespaces, "bone", "joint", VRM's centre "c".
const std::set<std::string> kNoise = {"mixamorig", "cc", "base", "j", "bip", "b", "def", "bone", "jnt", "joint", "c",
                                      "sk", "rig", "character"};
// Words of helper bones an animator does not key (IK targets, twist helpers, ends).
const std::set<std::string> kHelper = {"ik", "pole", "target", "end", "nub", "tip", "top", "mch", "org", "tweak",
                                       "master", "roll", "vis", "prop", "socket", "parent", "pivot", "bend"};

std::vector<std::string> words_of(const std::string& name) {
  std::vector<std::string> words;
  std::string w;
  auto flush = [&] {
    if (!w.empty()) words.push_back(w);
    w.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = name[i];
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    const bool digit = std::isdigit(c), upper = std::isupper(c);
    if (!w.empty()) {
      const unsigned char prev = name[i - 1];
      const bool after_lower = std::islower(prev), after_digit = std::isdigit(prev);
      // A new word at lower→Upper ("LeftArm"), letter↔digit ("Spine1", "01L"), and Upper→Upper+lower ("HTMLParser").
      const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      if ((upper && after_lower) || digit != after_digit || (upper && std::isupper(prev) && next_lower)) flush();
    }
    w += static_cast<char>(std::tolower(c));
  }
  flush();
  return words;
}

bool has(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

// The bone kind of what is left of a name once side, number and noise are gone.
std::string kind_of(const std::string& rest, char side, bool helper_word) {
  if (has(rest, "twist") && !has(rest, "neck")) return "";  // Character Creator's neck is "NeckTwist01"
  if (has(rest, "metacarpal") && !has(rest, "thumb")) return "";  // the Unreal mannequin's palm bones
  if (has(rest, "thumb")) return "thumb";
  if (has(rest, "index") || has(rest, "pointer")) return "f_index";
  if (has(rest, "middle")) return "f_middle";
  if (has(rest, "ring")) return "f_ring";
  if (has(rest, "pinky") || has(rest, "pinkie") || has(rest, "little") || has(rest, "small")) return "f_pinky";
  if (has(rest, "palm")) return "";
  if (has(rest, "finger")) return "finger";  // a mitten's one finger (assimp's "B_Finger1_Left")
  if (helper_word) return "";
  if (has(rest, "pelvis") || rest == "hips" || (rest == "hip" && side == 0)) return "hips";
  if (side != 0) {
    if (has(rest, "forearm") || has(rest, "lowerarm") || has(rest, "loarm") || rest == "elbow") return "forearm";
    if (rest == "arm" || has(rest, "upperarm") || has(rest, "uparm")) return "upper_arm";
    if (rest == "hand" || rest == "wrist") return "hand";
    if (has(rest, "clavicle") || has(rest, "shoulder") || has(rest, "collar")) return "shoulder";
    if (has(rest, "thigh") || has(rest, "upleg") || has(rest, "upperleg") || rest == "hip") return "thigh";
    if (has(rest, "shin") || has(rest, "calf") || has(rest, "lowerleg") || rest == "leg" || rest == "knee")
      return "shin";
    if (rest == "foot" || rest == "ankle") return "foot";
    return "";
  }
  if (has(rest, "neck")) return "neck";
  if (rest == "head") return "head";
  if (has(rest, "spine") || has(rest, "chest") || has(rest, "abdomen") || has(rest, "waist") || rest == "torso")
    return "spine";
  return "";
}

// VRM's segment words, in chain order.
int segment_word(const std::string& w) {
  if (w == "metacarpal") return 0;
  if (w == "proximal") return 1;
  if (w == "intermediate") return 2;
  if (w == "distal") return 3;
  return -1;
}

Reading read_name(const std::string& name) {
  std::string bare = name.substr(name.rfind(':') == std::string::npos ? 0 : name.rfind(':') + 1);
  Reading r;
  std::string rest;
  bool helper = false;
  for (const std::string& w : words_of(bare)) {
    if (w == "l" || w == "left") {
      r.side = 'L';
    } else if (w == "r" || w == "right") {
      r.side = 'R';
    } else if (std::isdigit(static_cast<unsigned char>(w[0]))) {
      r.number = std::stoi(w.substr(0, 6));
    } else if (segment_word(w) >= 0) {
      r.number = segment_word(w);
      if (w == "metacarpal") rest += w;  // a thumb's first bone; another finger's metacarpal is left out
    } else if (kHelper.count(w)) {
      helper = true;
    } else if (!kNoise.count(w)) {
      rest += w;
    }
  }
  if (rest.rfind("hand", 0) == 0 && rest != "hand") rest = rest.substr(4);  // Mixamo's "HandIndex"
  r.kind = kind_of(rest, r.side, helper);
  if (r.kind == "thumb" && has(rest, "metacarpal")) r.number = 0;
  if (r.kind == "hips" || r.kind == "head") r.side = 0;  // "B_Root_Pelvis_L": a pelvis has no side
  return r;
}

// Bone depth in the hierarchy, or 0 for every bone when no parents are given.
std::vector<int> depths(const std::vector<std::string>& names, const std::vector<std::string>& parents) {
  std::vector<int> depth(names.size(), 0);
  if (parents.size() != names.size()) return depth;
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < names.size(); ++i) index[names[i]] = i;
  for (size_t i = 0; i < names.size(); ++i) {
    std::string p = parents[i];
    for (size_t guard = 0; !p.empty() && index.count(p) && guard < names.size(); ++guard) {
      ++depth[i];
      p = parents[index[p]];
    }
  }
  return depth;
}

bool is_ancestor(size_t a, size_t b, const std::vector<std::string>& names, const std::vector<std::string>& parents) {
  if (parents.size() != names.size()) return false;
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < names.size(); ++i) index[names[i]] = i;
  for (size_t i = b, guard = 0; guard <= names.size(); ++guard) {
    if (i == a) return true;
    auto it = index.find(parents[i]);
    if (it == index.end()) return false;
    i = it->second;
  }
  return false;
}

// `count` places filled from `chain`: its first and last bone, evenly between;
// a shorter chain fills the first places and the last, one bone the first place
// only (Mixamo's one neck bone is the neck's first bone, spine.004).
std::vector<std::string> spread(const std::vector<std::string>& chain, size_t count) {
  std::vector<std::string> picked(count);
  if (chain.empty()) return picked;
  if (chain.size() == 1 || count == 1) {
    picked[0] = chain[0];
  } else if (chain.size() < count) {
    for (size_t i = 0; i + 1 < chain.size(); ++i) picked[i] = chain[i];
    picked[count - 1] = chain.back();
  } else {
    for (size_t k = 0; k < count; ++k)
      picked[k] = chain[(k * (chain.size() - 1) + (count - 1) / 2) / (count - 1)];  // k (n − 1) / (count − 1), rounded
  }
  return picked;
}

// A Rigify rig generated from the human metarig: its FK controls (upper_arm_fk.L …),
// the fingers' and shoulders' own controls, the spine's FK controls and the neck and head.
bool is_generated_rigify(const std::set<std::string>& names) {
  return names.count("upper_arm_fk.L") && names.count("upper_arm_fk.R") && names.count("torso");
}

std::map<std::string, std::string> rigify_controls(const std::set<std::string>& names) {
  std::map<std::string, std::string> m;
  auto take = [&](const std::string& a2b_name, const std::string& control) {
    if (names.count(control)) m[a2b_name] = control;
  };
  for (const char* s : {".L", ".R"}) {
    for (const char* limb : {"upper_arm", "forearm", "hand", "thigh", "shin", "foot"})
      take(std::string(limb) + s, std::string(limb) + "_fk" + s);
    take(std::string("shoulder") + s, std::string("shoulder") + s);
    for (const char* f : {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"})
      for (const char* j : {".01", ".02", ".03"}) take(f + std::string(j) + s, f + std::string(j) + s);
  }
  take("spine", "spine_fk");
  take("spine.001", "spine_fk.001");
  take("spine.002", "spine_fk.002");
  take("spine.003", "spine_fk.003");
  take("spine.004", "neck");
  take("spine.006", "head");
  return m;
}

}  // namespace

const std::vector<std::string>& mappable_bones() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v = required_bones();
    for (const char* s : {".L", ".R"})
      for (const char* b : {"thigh", "shin", "foot"}) v.push_back(std::string(b) + s);
    return v;
  }();
  return names;
}

BoneMap propose_bone_map(const std::vector<std::string>& names, const std::vector<std::string>& parents,
                         const std::string& target) {
  BoneMap m;
  m.target = target;
  for (const std::string& b : mappable_bones()) m.to_target[b] = "";
  const std::set<std::string> present(names.begin(), names.end());

  // The rig already uses a2b's (Rigify metarig) names, or is a generated Rigify rig.
  if (present.count("upper_arm.L") && present.count("spine.003") && !is_generated_rigify(present)) {
    for (auto& [a2b_name, t] : m.to_target) t = present.count(a2b_name) ? a2b_name : "";
    return m;
  }
  if (is_generated_rigify(present)) {
    for (const auto& [a2b_name, control] : rigify_controls(present)) m.to_target[a2b_name] = control;
    return m;
  }

  // Group the bones by what their names say, each group in chain order:
  // hierarchy depth, then the number in the name, then the rig's own order.
  const std::vector<int> depth = depths(names, parents);
  std::map<std::pair<std::string, char>, std::vector<size_t>> groups;
  std::vector<Reading> readings;
  for (size_t i = 0; i < names.size(); ++i) {
    readings.push_back(read_name(names[i]));
    if (!readings.back().kind.empty()) groups[{readings.back().kind, readings.back().side}].push_back(i);
  }
  for (auto& [key, members] : groups)
    std::stable_sort(members.begin(), members.end(), [&](size_t a, size_t b) {
      return std::make_pair(depth[a], readings[a].number) < std::make_pair(depth[b], readings[b].number);
    });
  auto chain = [&](const std::string& kind, char side) {
    std::vector<std::string> out;
    auto it = groups.find({kind, side});
    if (it != groups.end())
      for (size_t i : it->second) out.push_back(names[i]);
    return out;
  };
  auto first = [&](const std::string& kind, char side) {
    const std::vector<std::string> c = chain(kind, side);
    return c.empty() ? std::string() : c.front();
  };

  for (const char side : {'L', 'R'}) {
    const std::string s = side == 'L' ? ".L" : ".R";
    for (const char* limb : {"shoulder", "upper_arm", "forearm", "hand", "thigh", "shin", "foot"})
      m.to_target[limb + s] = first(limb, side);
    for (const char* finger : {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"}) {
      std::vector<std::string> segments = chain(finger, side);
      // A hand with one finger chain (a mitten) gives it to the middle finger.
      if (std::string(finger) == "f_middle" && segments.empty()) segments = chain("finger", side);
      for (size_t j = 0; j < 3 && j < segments.size(); ++j)
        m.to_target[std::string(finger) + ".0" + std::to_string(j + 1) + s] = segments[j];
    }
  }

  // The hips: of the candidates, the one above most of the thighs and the
  // spine's first bone (the shallowest on a tie).
  const std::vector<std::string> torso = chain("spine", 0);
  auto hips_candidates = groups.find({"hips", 0});
  if (hips_candidates != groups.end()) {
    std::vector<size_t> below;
    for (const std::string& b : {m.to_target["thigh.L"], m.to_target["thigh.R"], torso.empty() ? "" : torso.front()})
      if (!b.empty()) below.push_back(std::find(names.begin(), names.end(), b) - names.begin());
    size_t best = hips_candidates->second.front();
    int best_count = -1;
    for (size_t c : hips_candidates->second) {
      int count = 0;
      for (size_t b : below) count += is_ancestor(c, b, names, parents);
      if (count > best_count) best = c, best_count = count;
    }
    m.to_target["spine"] = names[best];
  }
  const std::vector<std::string> spine = spread(torso, 3);
  for (int k = 0; k < 3; ++k) m.to_target["spine.00" + std::to_string(k + 1)] = spine[k];
  // The neck and head: a rig without a head bone ends its neck chain with it (assimp's "B_Neck").
  std::vector<std::string> neck = chain("neck", 0);
  std::string head = first("head", 0);
  if (head.empty() && neck.size() >= 2) {
    head = neck.back();
    neck.pop_back();
  }
  const std::vector<std::string> necks = spread(neck, 2);
  m.to_target["spine.004"] = necks[0];
  m.to_target["spine.005"] = necks[1];
  m.to_target["spine.006"] = head;
  return m;
}

std::string bone_map_json(const BoneMap& map) {
  nlohmann::ordered_json j;
  j["format"] = "a2b-bone-map";
  j["format_version"] = 1;
  j["target"] = map.target;
  j["prefixes"] = map.prefixes;
  nlohmann::ordered_json bones = nlohmann::ordered_json::object();
  for (const std::string& b : mappable_bones()) {
    auto it = map.to_target.find(b);
    if (it == map.to_target.end()) continue;
    bones[b] = it->second.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(it->second);
  }
  for (const auto& [b, t] : map.to_target)  // bones a hand-written map added beyond the mappable ones
    if (!bones.contains(b)) bones[b] = t.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(t);
  j["bones"] = bones;
  return j.dump(1) + "\n";
}

}  // namespace a2b::rig
