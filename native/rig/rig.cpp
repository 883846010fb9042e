// Rig and bone-map files (rigs/README.md): parsing, checking, rest frames.
#include "rig/rig.h"

#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/limits.h"
#include "common/utf8.h"

namespace a2b::rig {
namespace {

using nlohmann::json;

// Parses a rig or bone map's text after the limits on its size and nesting.
json parse_json(const std::string& text, const std::string& path, const char* what, uint64_t max_bytes) {
  const std::string breach = json_limit_breach(text, max_bytes, what);
  if (!breach.empty()) throw RigError(path + ": " + breach);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw RigError(path + ": not valid JSON (" + valid_utf8(e.what()) + ")");  // it quotes the bytes it read
  }
}

std::string read_text(const std::string& path, const char* what, uint64_t max_bytes) {
  std::string text, why;
  if (!read_whole_file(path, max_bytes, what, text, why)) throw RigError(path + ": " + why);
  return text;
}

// A whole number in [lo, hi] (checked before it is converted, as a JSON
// number may be 1e300), or `fallback` when the key is absent.
int whole_number(const json& j, const char* key, int fallback, int lo, int hi, const std::string& path,
                 const std::string& field) {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  if (!v.is_number() || v.get<double>() != std::floor(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi)
    throw RigError(path + ": " + field + " must be a whole number in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], found " + v.dump());
  return static_cast<int>(v.get<double>());
}

// An array of the rig with at most `max` entries.
const json& bounded(const json& a, size_t max, const std::string& path, const std::string& what) {
  if (a.size() > max)
    throw RigError(path + ": " + what + " has " + std::to_string(a.size()) + " entries; a2b reads at most " +
                   std::to_string(max));
  return a;
}

Vec3 vec3(const json& j, const std::string& path, const std::string& field) {
  if (!j.is_array() || j.size() != 3) throw RigError(path + ": " + field + " must be a list of 3 numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw RigError(path + ": " + field + " must be a list of 3 numbers");
    v[i] = j[i].get<double>();
    if (!std::isfinite(v[i])) throw RigError(path + ": " + field + " is not finite");
  }
  return v;
}

const json& need(const json& j, const char* key, const std::string& path, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw RigError(path + ": " + where + " lacks '" + key + "'");
  return j[key];
}

}  // namespace

// The checks of load_rig on parsed JSON.
Rig parse_rig_json(const nlohmann::json& j, const std::string& path);

Quat bone_rest_orientation(const Vec3& head, const Vec3& tail, double roll) {
  Vec3 nor = tail - head;
  const double n = nor.norm();
  nor = n > 0 ? Vec3(nor / n) : Vec3::UnitY();
  const double x = nor.x(), y = nor.y(), z = nor.z();
  double theta = 1.0 + y;
  const double theta_alt = x * x + z * z;
  Eigen::Matrix3d b;
  const double safe = 6.1e-3, critical = 2.5e-4;
  if (theta > safe || theta_alt > critical * critical) {
    if (theta <= safe) theta = theta_alt * 0.5 + theta_alt * theta_alt * 0.125;
    b << 1 - x * x / theta, x, -x * z / theta,  //
        -x, y, -z,                              //
        -x * z / theta, z, 1 - z * z / theta;
  } else {
    b = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  }
  const Eigen::Matrix3d m = Eigen::AngleAxisd(roll, nor).toRotationMatrix() * b;
  return Quat(m).normalized();
}

const std::vector<std::string>& required_bones() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v = {"spine", "spine.001", "spine.002", "spine.003", "spine.004", "spine.005", "spine.006"};
    for (const char* s : {"L", "R"}) {
      for (const char* b : {"shoulder", "upper_arm", "forearm", "hand"}) v.push_back(std::string(b) + "." + s);
      for (const char* f : {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"})
        for (int j = 1; j <= 3; ++j) v.push_back(std::string(f) + ".0" + std::to_string(j) + "." + s);
    }
    return v;
  }();
  return names;
}

int Rig::find(const std::string& name) const {
  auto it = index.find(name);
  return it == index.end() ? -1 : it->second;
}

int Rig::bone(const std::string& name) const {
  const int i = find(name);
  if (i < 0) throw RigError(path + ": the rig has no bone '" + name + "'");
  return i;
}

int Rig::prop(const std::string& name) const {
  for (size_t i = 0; i < props.size(); ++i)
    if (props[i].name == name) return static_cast<int>(i);
  return -1;
}

Vec3 Rig::rest_point(const BonePoint& p) const {
  const Bone& b = bones[p.bone];
  return b.head + b.rest * p.local;
}

namespace {
bool is_black(int midi) {
  static const bool black_pc[12] = {false, true, false, true, false, false, true, false, true, false, true, false};
  return black_pc[((midi % 12) + 12) % 12];
}
}  // namespace

std::vector<Keyboard::Key> Keyboard::layout() const {
  std::vector<Key> out;
  int whites = 0;
  const double step = direction * white_width;
  for (int m = lowest_midi; m < lowest_midi + keys; ++m) {
    Key k;
    k.midi = m;
    k.black = is_black(m);
    if (k.black) {
      // At the back, as on a piano: the white keys' front 55 mm are free of them.
      k.centre = origin + Vec3(whites * step, -(white_length - black_length / 2), black_height / 2);
      k.size = Vec3(black_width, black_length, black_height);
    } else {
      k.centre = origin + Vec3((whites + 0.5) * step, -white_length / 2, -white_height / 2);
      k.size = Vec3(white_width * 0.96, white_length, white_height);
      ++whites;
    }
    out.push_back(k);
  }
  return out;
}

double Keyboard::surface_height(double x, double y) const {
  if (y > y_front() - (white_length - black_length) || y < y_back()) return origin.z();
  // Black keys sit on the boundaries between white keys: boundary b follows
  // white key b − 1 (from the lowest), and has one unless that white is an E or a B.
  const double along = (x - origin.x()) / (direction * white_width);
  const int b = static_cast<int>(std::lround(along));
  if (b < 1 || std::fabs(along - b) * white_width > black_width / 2) return origin.z();
  static const int white_pc[7] = {0, 2, 4, 5, 7, 9, 11};
  int first = 0;  // the lowest key's place among an octave's whites (the loader refuses a black lowest key)
  while (first < 6 && white_pc[first] < ((lowest_midi % 12) + 12) % 12) ++first;
  const int w = first + b - 1;  // white key b − 1, counted from the C below the lowest key
  const int midi = lowest_midi - white_pc[first] + 12 * (w / 7) + white_pc[w % 7];
  if (is_black(midi + 1) && midi + 1 < lowest_midi + keys) return origin.z() + black_height;
  return origin.z();
}

double Keyboard::top_of(int midi) const {
  return origin.z() + (is_black(midi) ? black_height : 0.0);
}

double Keyboard::width() const {
  int whites = 0;
  for (int m = lowest_midi; m < lowest_midi + keys; ++m) whites += !is_black(m);
  return whites * white_width;
}
double Keyboard::x_min() const { return direction > 0 ? origin.x() : origin.x() - width(); }
double Keyboard::x_max() const { return direction > 0 ? origin.x() + width() : origin.x(); }

namespace {

BonePoint bone_point(const Rig& rig, const std::string& bone, const Vec3& armature_point) {
  BonePoint p;
  p.bone = rig.bone(bone);
  const Bone& b = rig.bones[p.bone];
  p.local = b.rest.conjugate() * (armature_point - b.head);
  return p;
}

Shape parse_shape(const json& s, const std::string& path, const std::string& where) {
  Shape out;
  const std::string kind = need(s, "shape", path, where).get<std::string>();
  out.material = s.value("material", "mannequin");
  if (kind == "capsule") {
    out.kind = Shape::Capsule;
    const json& r = need(s, "radius", path, where);
    out.r0 = r.is_array() ? r.at(0).get<double>() : r.get<double>();
    out.r1 = r.is_array() ? r.at(1).get<double>() : out.r0;
  } else if (kind == "ellipsoid") {
    out.kind = Shape::Ellipsoid;
    out.a = vec3(need(s, "center", path, where), path, where + ".center");
    out.b = vec3(need(s, "radii", path, where), path, where + ".radii");
  } else if (kind == "box") {
    out.kind = Shape::Box;
    out.a = vec3(need(s, "center", path, where), path, where + ".center");
    out.b = vec3(need(s, "size", path, where), path, where + ".size");
  } else if (kind == "cylinder") {
    out.kind = Shape::Cylinder;
    out.a = vec3(need(s, "from", path, where), path, where + ".from");
    out.b = vec3(need(s, "to", path, where), path, where + ".to");
    out.r0 = out.r1 = need(s, "radius", path, where).get<double>();
  } else if (kind == "keys") {
    out.kind = Shape::Keys;
    out.material2 = s.value("black_material", "key_black");
  } else {
    throw RigError(path + ": " + where + " has shape '" + kind +
                   "', expected capsule, ellipsoid, box, cylinder or keys");
  }
  return out;
}

}  // namespace

Rig load_rig(const std::string& path) { return parse_rig(read_text(path, "rig", limits::kMaxRigBytes), path); }

Rig parse_rig(const std::string& text, const std::string& path) {
  return parse_rig_json(parse_json(text, path, "rig", limits::kMaxRigBytes), path);
}

Rig parse_rig_json(const nlohmann::json& j, const std::string& path) {
  Rig rig;
  rig.path = path;
  try {
    if (j.value("format", "") != "a2b-rig") throw RigError(path + ": not an a2b rig (format must be \"a2b-rig\")");
    const int version = whole_number(j, "format_version", 0, 0, 1 << 30, path, "format_version");
    if (version != 1) throw RigError(path + ": rig format_version " + std::to_string(version) + ", expected 1");
    rig.name = j.value("name", "");
    rig.instrument = j.value("instrument", "");
    if (rig.instrument != "piano" && rig.instrument != "violin")
      throw RigError(path + ": instrument '" + rig.instrument + "', expected piano or violin");

    size_t shapes = 0;  // of the mesh and the props together
    for (const json& jb : bounded(need(j, "bones", path, "the rig"), limits::kMaxRigBones, path, "bones")) {
      Bone b;
      b.name = need(jb, "name", path, "a bone").get<std::string>();
      if (rig.index.count(b.name)) throw RigError(path + ": bone '" + b.name + "' is defined twice");
      const std::string where = "bone '" + b.name + "'";
      if (jb.contains("parent") && !jb["parent"].is_null()) {
        const std::string parent = jb["parent"].get<std::string>();
        auto it = rig.index.find(parent);
        if (it == rig.index.end())
          throw RigError(path + ": " + where + " has parent '" + parent + "', which is not defined before it");
        b.parent = it->second;
      }
      b.head = vec3(need(jb, "head", path, where), path, where + ".head");
      b.tail = vec3(need(jb, "tail", path, where), path, where + ".tail");
      b.roll = jb.value("roll", 0.0);
      b.length = (b.tail - b.head).norm();
      if (!(b.length > 1e-4)) throw RigError(path + ": " + where + " has length 0 (head equals tail)");
      b.rest = bone_rest_orientation(b.head, b.tail, b.roll);
      if (b.parent >= 0) {
        const Bone& p = rig.bones[b.parent];
        b.local_rest = (p.rest.conjugate() * b.rest).normalized();
        b.local_head = p.rest.conjugate() * (b.head - p.head);
      } else {
        b.local_rest = b.rest;
        b.local_head = b.head;
      }
      rig.index[b.name] = static_cast<int>(rig.bones.size());
      rig.bones.push_back(b);
    }
    for (const std::string& name : required_bones()) rig.bone(name);

    if (j.contains("limits"))
      for (const auto& [name, lim] : j["limits"].items()) {
        Bone& b = rig.bones[rig.bone(name)];
        b.max_swing = lim.value("swing", 180.0) * M_PI / 180;
        b.max_twist = lim.value("twist", 180.0) * M_PI / 180;
        if (lim.contains("flex")) {
          const json& f = lim["flex"];
          if (!f.is_array() || f.size() != 2 || !f[0].is_number() || !f[1].is_number() ||
              !(f[0].get<double>() < f[1].get<double>()))
            throw RigError(path + ": limits of bone '" + name + "': flex must be [min, max] in degrees with min < max");
          b.hinge = true;
          b.flex_min = f[0].get<double>() * M_PI / 180;
          b.flex_max = f[1].get<double>() * M_PI / 180;
          b.max_spread = lim.value("spread", 90.0) * M_PI / 180;
        }
      }

    if (j.contains("points"))
      for (const auto& [name, p] : j["points"].items())
        rig.points[name] = bone_point(rig, need(p, "bone", path, "point '" + name + "'").get<std::string>(),
                                      vec3(need(p, "point", path, "point '" + name + "'"), path, "point " + name));

    const json& kps = need(j, "keypoints", path, "the rig");
    if (!kps.is_array() || kps.size() != 50)
      throw RigError(path + ": keypoints must list the 50 keypoints (DESIGN.md order), found " +
                     std::to_string(kps.size()));
    for (int k = 0; k < 50; ++k) {
      const json& jk = kps[k];
      Keypoint& kp = rig.keypoints[k];
      kp.name = jk.value("name", "");
      const std::string where = "keypoint " + std::to_string(k) + " (" + kp.name + ")";
      const int bi = rig.bone(need(jk, "bone", path, where).get<std::string>());
      const Bone& b = rig.bones[bi];
      if (jk.contains("point")) {
        const std::string pn = jk["point"].get<std::string>();
        auto it = rig.points.find(pn);
        if (it == rig.points.end()) throw RigError(path + ": " + where + " names point '" + pn + "', which is not defined");
        kp.at = it->second;
      } else {
        const std::string at = jk.value("at", "head");
        if (at != "head" && at != "tail") throw RigError(path + ": " + where + " has at '" + at + "', expected head or tail");
        kp.at = bone_point(rig, b.name, at == "head" ? b.head : b.tail);
      }
    }

    const json& hands = need(j, "hands", path, "the rig");
    for (int h = 0; h < 2; ++h) {
      const char* side = h == 0 ? "R" : "L";
      Hand& hand = rig.hands[h];
      hand.hand = rig.bone(std::string("hand.") + side);
      hand.palm_hint = vec3(need(need(hands, side, path, "hands"), "palm_hint", path, std::string("hands.") + side), path,
                            "palm_hint").normalized();
      // Out of the palm: (index root − wrist) × (pinky root − wrist) points to the
      // back of the left hand and to the palm side of the right hand.
      const Bone& hb = rig.bones[hand.hand];
      const Vec3 a = rig.bones[rig.bone(std::string("f_index.01.") + side)].head - hb.head;
      const Vec3 b = rig.bones[rig.bone(std::string("f_pinky.01.") + side)].head - hb.head;
      Vec3 n = a.cross(b).normalized() * (h == 0 ? 1.0 : -1.0);
      hand.palm_normal_local = hb.rest.conjugate() * n;
    }

    for (const json& s : bounded(need(j, "mesh", path, "the rig"), limits::kMaxRigShapes, path, "mesh")) {
      ++shapes;
      const std::string bone = need(s, "bone", path, "a mesh shape").get<std::string>();
      Shape sh = parse_shape(s, path, "mesh shape of '" + bone + "'");
      sh.bone = rig.bone(bone);
      if (sh.kind == Shape::Capsule) {
        sh.a = rig.bones[sh.bone].head;
        sh.b = rig.bones[sh.bone].tail;
      }
      rig.mesh.push_back(sh);
    }

    if (j.contains("keyboard")) {
      const json& k = j["keyboard"];
      Keyboard kb;
      kb.keys = whole_number(k, "keys", 88, 1, 128, path, "keyboard.keys");
      kb.lowest_midi = whole_number(k, "lowest_midi", 21, 0, 127, path, "keyboard.lowest_midi");
      if (kb.lowest_midi + kb.keys > 128)
        throw RigError(path + ": keyboard.lowest_midi + keyboard.keys must be at most 128 (MIDI notes end at 127)");
      if (is_black(kb.lowest_midi))  // as on every keyboard; Keyboard::surface_height counts from that white key
        throw RigError(path + ": keyboard.lowest_midi " + std::to_string(kb.lowest_midi) + " is a black key; a keyboard starts on a white one");
      kb.white_width = k.value("white_width", kb.white_width);
      kb.white_length = k.value("white_length", kb.white_length);
      kb.white_height = k.value("white_height", kb.white_height);
      kb.black_width = k.value("black_width", kb.black_width);
      kb.black_length = k.value("black_length", kb.black_length);
      kb.black_height = k.value("black_height", kb.black_height);
      kb.wrist_height = k.value("wrist_height", kb.wrist_height);
      kb.key_travel = k.value("key_travel", kb.key_travel);
      if (!(kb.key_travel > 0 && kb.key_travel <= kb.white_height))
        throw RigError(path + ": keyboard.key_travel must be above 0 and at most keyboard.white_height (metres)");
      kb.origin = vec3(need(k, "origin", path, "keyboard"), path, "keyboard.origin");
      kb.direction = whole_number(k, "direction", 1, -1, 1, path, "keyboard.direction");
      if (kb.direction == 0) throw RigError(path + ": keyboard.direction must be 1 (+X) or -1 (-X), not 0");
      rig.keyboard = kb;
    }
    if (rig.instrument == "piano" && !rig.keyboard)
      throw RigError(path + ": a piano rig needs a 'keyboard' (its key positions)");

    for (const json& jp : bounded(need(j, "props", path, "the rig"), limits::kMaxRigProps, path, "props")) {
      Prop p;
      p.name = need(jp, "name", path, "a prop").get<std::string>();
      const std::string where = "prop '" + p.name + "'";
      p.animated = jp.value("animated", false);
      int n = 0;
      for (const json& s : need(jp, "shapes", path, where)) {
        if (++shapes > limits::kMaxRigShapes)
          throw RigError(path + ": the mesh and the props have more than " + std::to_string(limits::kMaxRigShapes) +
                         " shapes; a2b reads at most that many");
        p.shapes.push_back(parse_shape(s, path, where + " shape " + std::to_string(n++)));
      }
      if (jp.contains("points"))
        for (const auto& [name, v] : jp["points"].items()) p.points[name] = vec3(v, path, where + ".points." + name);
      if (p.animated) {
        const json& at = need(jp, "attach", path, where);
        p.attach = bone_point(rig, need(at, "bone", path, where + ".attach").get<std::string>(),
                              vec3(need(at, "point", path, where + ".attach"), path, where + ".attach.point"));
        const json& aim = need(jp, "aim", path, where);
        if (aim.contains("prop")) {
          p.aim_prop = rig.prop(aim["prop"].get<std::string>());
          if (p.aim_prop < 0)
            throw RigError(path + ": " + where + " aims at prop '" + aim["prop"].get<std::string>() +
                           "', which is not defined before it");
          p.aim_prop_point = need(aim, "point", path, where + ".aim").get<std::string>();
          if (!rig.props[p.aim_prop].points.count(p.aim_prop_point))
            throw RigError(path + ": " + where + " aims at point '" + p.aim_prop_point + "' that prop '" +
                           rig.props[p.aim_prop].name + "' does not define");
        } else {
          p.aim_bone = bone_point(rig, need(aim, "bone", path, where + ".aim").get<std::string>(),
                                  vec3(need(aim, "point", path, where + ".aim"), path, where + ".aim.point"));
        }
        p.axis = vec3(need(jp, "axis", path, where), path, where + ".axis").normalized();
        p.up = vec3(need(jp, "up", path, where), path, where + ".up").normalized();
        const json& uh = need(jp, "up_hint", path, where);
        p.up_bone = rig.bone(need(uh, "bone", path, where + ".up_hint").get<std::string>());
        p.up_local = rig.bones[p.up_bone].rest.conjugate() *
                     vec3(need(uh, "vector", path, where + ".up_hint"), path, where + ".up_hint.vector").normalized();
      }
      rig.props.push_back(std::move(p));
    }
    if (rig.instrument == "violin" && (rig.prop("violin") < 0 || rig.prop("bow") < 0 ||
                                       !rig.props[rig.prop("violin")].animated || !rig.props[rig.prop("bow")].animated))
      throw RigError(path + ": a violin rig needs animated props 'violin' and 'bow'");
  } catch (const json::exception& e) {
    throw RigError(path + ": " + e.what());
  }
  return rig;
}

std::string BoneMap::strip(const std::string& name) const {
  for (const std::string& p : prefixes)
    if (name.size() > p.size() && name.compare(0, p.size(), p) == 0) return name.substr(p.size());
  return name;
}

std::string BoneMap::source_of(const std::string& target_name) const {
  const std::string bare = strip(target_name);
  for (const auto& [src, dst] : to_target)
    if (!dst.empty() && strip(dst) == bare) return src;
  return "";
}

std::string BoneMap::find_target(const std::string& a2b_name, const std::vector<std::string>& target_bones) const {
  auto it = to_target.find(a2b_name);
  if (it == to_target.end() || it->second.empty()) return "";
  const std::string bare = strip(it->second);
  for (const std::string& t : target_bones)
    if (strip(t) == bare) return t;
  return "";
}

BoneMap load_bone_map(const std::string& path) {
  return parse_bone_map(read_text(path, "bone map", limits::kMaxBoneMapBytes), path);
}

BoneMap parse_bone_map(const std::string& text, const std::string& path) {
  const json j = parse_json(text, path, "bone map", limits::kMaxBoneMapBytes);
  BoneMap m;
  m.path = path;
  try {
    if (j.value("format", "") != "a2b-bone-map")
      throw RigError(path + ": not an a2b bone map (format must be \"a2b-bone-map\")");
    m.target = j.value("target", "");
    if (j.contains("prefixes"))
      m.prefixes = bounded(j["prefixes"], limits::kMaxBoneMapPrefixes, path, "prefixes").get<std::vector<std::string>>();
    std::set<std::string> seen;
    for (const auto& [src, dst] : bounded(need(j, "bones", path, "the bone map"), limits::kMaxRigBones, path, "bones").items()) {
      const std::string d = dst.is_null() ? "" : dst.get<std::string>();
      if (!d.empty() && !seen.insert(d).second)
        throw RigError(path + ": target bone '" + d + "' is mapped from two a2b bones");
      m.to_target[src] = d;
    }
    for (const std::string& b : required_bones())
      if (!m.to_target.count(b)) throw RigError(path + ": the bone map does not say where bone '" + b + "' goes");
  } catch (const json::exception& e) {
    throw RigError(path + ": " + e.what());
  }
  return m;
}

}  // namespace a2b::rig
