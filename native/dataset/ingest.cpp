#include "dataset/ingest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "audio/audio.h"
#include "common/error.h"
#include "common/limits.h"
#include "common/utf8.h"
#include "features/feature_set.h"
#include "model/model.h"
#include "pipeline/pipeline.h"

namespace a2b::dataset {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {


bool read_points(const json& a, int count, float* xy, float* c, int stride_out_offset, std::string& why,
                 const char* what) {
  if (!a.is_array()) {
    why = std::string(what) + " is not an array";
    return false;
  }
  if (a.empty()) return true;  // not seen: stays zero, c = 0
  if (static_cast<int>(a.size()) != 3 * count) {
    why = std::string(what) + " has " + std::to_string(a.size()) + " numbers, expected " + std::to_string(3 * count);
    return false;
  }
  for (int i = 0; i < count; ++i) {
    for (int k = 0; k < 3; ++k)
      if (!a[3 * i + k].is_number()) {
        why = std::string(what) + " holds a value that is not a number";
        return false;
      }
    // Read as double and checked before narrowing: a float cannot hold 1e300.
    const double x = a[3 * i].get<double>(), y = a[3 * i + 1].get<double>(), conf = a[3 * i + 2].get<double>();
    for (double v : {x, y, conf})
      if (!(std::abs(v) <= std::numeric_limits<float>::max())) {
        why = std::string(what) + " holds a value beyond float range";
        return false;
      }
    xy[2 * (stride_out_offset + i)] = x, xy[2 * (stride_out_offset + i) + 1] = y, c[stride_out_offset + i] = conf;
  }
  return true;
}

// Frame number of an OpenPose file name (…_000000000123_keypoints.json), or -1.
int64_t frame_number(const std::string& name) {
  std::string s = name;
  const std::string suffix = "_keypoints.json";
  if (s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0)
    s.resize(s.size() - suffix.size());
  else if (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0)
    s.resize(s.size() - 5);
  size_t i = s.size();
  while (i > 0 && std::isdigit(static_cast<unsigned char>(s[i - 1]))) --i;
  if (i == s.size() || s.size() - i > 15) return -1;
  return std::stoll(s.substr(i));
}

Sidecar read_sidecar(const fs::path& dir) {
  const fs::path p = dir / "take.json";
  if (!fs::is_regular_file(p))
    throw InvalidInput(p.string() + ": the take has no sidecar; write one with image_width, image_height, fps and "
                       "audio (OpenPose JSON alone gives neither the image size nor the sound)");
  std::string text, why;
  if (!read_whole_file(p.string(), limits::kMaxSidecarBytes, "sidecar", text, why))
    throw InvalidInput(p.string() + ": " + why);
  Sidecar s = parse_sidecar(text, dir.string());
  if (!fs::is_directory(s.keypoints)) throw InvalidInput(s.keypoints.string() + ": the keypoint folder does not exist");
  return s;
}

// Median of each body point 0–7 over the given frames.
std::array<float, 16> median_body(const std::vector<Detection>& frames, const std::vector<char>& use) {
  std::array<float, 16> m{};
  std::vector<float> v;
  for (int k = 0; k < 16; ++k) {
    v.clear();
    for (size_t f = 0; f < frames.size(); ++f)
      if (use[f] && frames[f].c[k / 2] > 0) v.push_back(frames[f].xy[k]);
    if (v.empty()) {
      m[k] = NAN;
      continue;
    }
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    m[k] = v[v.size() / 2];
  }
  return m;
}

struct Frames {
  Sidecar side;
  std::vector<Detection> chosen;  // the tracked person per frame (zeros when none)
  std::vector<std::string> drop;  // "" kept, else the reason
  int64_t several = 0;
};

Frames read_frames(const Sidecar& side, const IngestOptions& o) {
  std::vector<std::pair<int64_t, fs::path>> files;
  for (const auto& e : fs::directory_iterator(side.keypoints))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back({frame_number(e.path().filename().string()), e.path()});
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return a.second.filename() < b.second.filename(); });
  if (files.empty()) throw InvalidInput(side.keypoints.string() + ": no OpenPose .json files in the folder");
  bool numbered = true;
  for (const auto& f : files) numbered = numbered && f.first >= 0;
  int64_t n = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    if (!numbered) files[i].first = static_cast<int64_t>(i);
    n = std::max(n, files[i].first + 1);
  }
  if (n > limits::kMaxTakeFrames)
    throw InvalidInput(side.keypoints.string() + ": frame numbers reach " + std::to_string(n - 1) + "; a2b reads at most " +
                       std::to_string(limits::kMaxTakeFrames) + " frames per take");
  Frames fr;
  fr.side = side;
  fr.chosen.assign(n, Detection{});
  fr.drop.assign(n, "missing_file");
  std::vector<std::vector<Detection>> people(n);
  bool any_large = false;
  for (const auto& [k, path] : files) {
    std::string why, text;
    if (!read_whole_file(path.string(), limits::kMaxOpenPoseFrameBytes, "OpenPose", text, why) ||
        !parse_openpose(text, people[k], why)) {
      fr.drop[k] = "malformed";
      continue;
    }
    fr.drop[k] = people[k].empty() ? "no_person" : "";
    // Coordinates in the image's scale; a point far outside the image (3e38,
    // an overflow to Inf) drops its frame, rather than fill the dataset with NaN.
    const float far_x = limits::kMaxCoordinateImageMultiple * side.width;
    const float far_y = limits::kMaxCoordinateImageMultiple * side.height;
    bool absurd = false;
    for (Detection& d : people[k])
      for (int i = 0; i < 50; ++i) {
        if (d.c[i] <= 0) {
          d.xy[2 * i] = d.xy[2 * i + 1] = 0;
          continue;
        }
        float& x = d.xy[2 * i];
        float& y = d.xy[2 * i + 1];
        if (std::abs(x) > 1.5f || std::abs(y) > 1.5f) any_large = true;
        if (side.scale == "unit") x *= side.width, y *= side.height;
        else if (side.scale == "signed") x = (x + 1) * 0.5f * side.width, y = (y + 1) * 0.5f * side.height;
        if (!(std::abs(x) <= far_x && std::abs(y) <= far_y)) absurd = true;
      }
    if (absurd) {
      fr.drop[k] = "absurd_coordinates";
      people[k].clear();
    }
  }
  bool any_point = false;
  for (const auto& ps : people)
    for (const Detection& d : ps)
      for (float c : d.c) any_point = any_point || c > 0;
  if (side.scale == "pixels" && any_point && !any_large)
    throw InvalidInput(side.dir.string() + "/take.json: every coordinate is within [-1.5, 1.5], so they look normalised "
                       "(OpenPose --keypoint_scale 3 or 4) but the sidecar says pixels; set \"keypoint_scale\" to "
                       "\"unit\" or \"signed\"");

  // The performer: tracked from the reference, the median neck of the frames
  // that show exactly one person (else the first person seen).
  auto centre = [](const Detection& d, float& x, float& y) {
    double sx = 0, sy = 0, w = 0;
    for (int i = 0; i < 8; ++i)
      if (d.c[i] > 0) sx += d.xy[2 * i], sy += d.xy[2 * i + 1], w += 1;
    if (w == 0) return false;
    x = static_cast<float>(sx / w), y = static_cast<float>(sy / w);
    return true;
  };
  std::vector<float> xs, ys;
  for (const auto& ps : people)
    if (ps.size() == 1) {
      float x, y;
      if (centre(ps[0], x, y)) xs.push_back(x), ys.push_back(y);
    }
  float tx = side.width / 2.0f, ty = side.height / 2.0f;
  if (!xs.empty()) {
    std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
    std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
    tx = xs[xs.size() / 2], ty = ys[ys.size() / 2];
  }
  const double jump = o.max_jump * side.width;
  for (int64_t k = 0; k < n; ++k) {
    if (people[k].empty()) continue;
    if (people[k].size() > 1) ++fr.several;
    double best = 1e300;
    int pick = 0;
    for (size_t i = 0; i < people[k].size(); ++i) {
      float x, y;
      if (!centre(people[k][i], x, y)) continue;
      const double d = std::hypot(x - tx, y - ty);
      if (d < best) best = d, pick = static_cast<int>(i);
    }
    fr.chosen[k] = people[k][pick];
    if (!o.filter) continue;
    float x, y;
    if (best > jump) {  // nobody near the tracked performer: someone else
      fr.drop[k] = "jump";
      continue;
    }
    if (centre(fr.chosen[k], x, y)) tx = x, ty = y;
  }
  if (!o.filter) {
    for (int64_t k = 0; k < n; ++k)
      if (fr.drop[k] != "missing_file" && fr.drop[k] != "malformed" && fr.drop[k] != "no_person" &&
          fr.drop[k] != "absurd_coordinates")
        fr.drop[k] = "";
    return fr;
  }

  // Points: missing, low confidence; then jumps from the previous kept frame.
  int64_t last = -1;
  for (int64_t k = 0; k < n; ++k) {
    if (!fr.drop[k].empty()) continue;
    const Detection& d = fr.chosen[k];
    bool missing = false, low = false;
    for (int i = 0; i < 50; ++i) {
      if (d.c[i] <= 0) missing = true;
      else if (d.c[i] < o.min_confidence) low = true;
    }
    if (missing) {
      fr.drop[k] = "missing";
      continue;
    }
    if (low) {
      fr.drop[k] = "low_confidence";
      continue;
    }
    if (last >= 0 && k - last <= static_cast<int64_t>(std::lround(side.fps / 2))) {
      double worst = 0;
      for (int i = 0; i < 100; ++i) worst = std::max(worst, double(std::abs(d.xy[i] - fr.chosen[last].xy[i])));
      if (worst > jump * (k - last)) {  // the threshold grows with the frames between
        fr.drop[k] = "jump";
        continue;
      }
    }
    last = k;
  }
  return fr;
}

// `base`, or base-2, base-3, … when taken; the result is added to `taken`.
std::string unique_name(const std::string& base, std::set<std::string>& taken) {
  std::string name = base;
  for (int n = 2; taken.count(name); ++n) name = base + "-" + std::to_string(n);
  taken.insert(name);
  return name;
}

}  // namespace

Sidecar parse_sidecar(const std::string& text, const std::string& take_dir) {
  const std::string p = (fs::path(take_dir) / "take.json").string();
  const std::string breach = json_limit_breach(text, limits::kMaxSidecarBytes, "sidecar");
  if (!breach.empty()) throw InvalidInput(p + ": " + breach);
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw InvalidInput(p + ": the sidecar is not valid JSON");
  if (!j.is_object()) throw InvalidInput(p + ": the sidecar is not a JSON object");
  auto need_number = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number())
      throw InvalidInput(p + ": the sidecar needs a number \"" + key + "\"");
    return j[key].get<double>();
  };
  auto optional_string = [&](const char* key, const char* fallback) {
    if (!j.contains(key)) return std::string(fallback);
    if (!j[key].is_string()) throw InvalidInput(p + ": the sidecar's \"" + key + "\" is not a string");
    return j[key].get<std::string>();
  };
  // Range-checked as numbers, before they become ints.
  const double width = need_number("image_width"), height = need_number("image_height"), fps = need_number("fps");
  if (!(width >= 16 && width <= 65536 && height >= 16 && height <= 65536 && fps > 1 && fps < 1000)) {
    char msg[160];
    std::snprintf(msg, sizeof msg, ": image size %gx%g or fps %g is out of range (16-65536 pixels, 1-1000 fps)", width,
                  height, fps);
    throw InvalidInput(p + msg);
  }
  Sidecar s;
  s.dir = take_dir;
  s.width = static_cast<int>(width), s.height = static_cast<int>(height), s.fps = fps;
  if (!j.contains("audio") || !j["audio"].is_string())
    throw InvalidInput(p + ": the sidecar needs \"audio\", the recording's file name");
  s.audio = s.dir / j["audio"].get<std::string>();
  s.keypoints = s.dir / optional_string("keypoints", "pose");
  s.instrument = optional_string("instrument", "");
  s.scale = optional_string("keypoint_scale", "pixels");
  if (s.scale != "pixels" && s.scale != "unit" && s.scale != "signed")
    throw InvalidInput(p + ": keypoint_scale '" + s.scale + "' is not one of pixels, unit, signed");
  s.split = optional_string("split", "train");
  s.piece = optional_string("piece", optional_string("source", s.dir.lexically_normal().string().c_str()).c_str());
  return s;
}

bool parse_openpose(const std::string& text, std::vector<Detection>& people, std::string& why) {
  people.clear();
  why = json_limit_breach(text, limits::kMaxOpenPoseFrameBytes, "frame");
  if (!why.empty()) return false;
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    why = "not valid JSON";
    return false;
  }
  if (!j.is_object() || !j.contains("people") || !j["people"].is_array()) {
    why = "no \"people\" array";
    return false;
  }
  if (j["people"].size() > limits::kMaxPeoplePerFrame) {
    why = "the frame has " + std::to_string(j["people"].size()) + " people; a2b reads at most " +
          std::to_string(limits::kMaxPeoplePerFrame);
    return false;
  }
  for (const json& p : j["people"]) {
    if (!p.is_object()) {
      why = "a person is not an object";
      return false;
    }
    Detection d;
    const json empty = json::array();
    const json& pose = p.contains("pose_keypoints_2d") ? p["pose_keypoints_2d"] : empty;
    if (!pose.is_array() || (pose.size() != 75 && pose.size() != 54 && !pose.empty())) {
      why = "pose_keypoints_2d has " + std::to_string(pose.is_array() ? pose.size() : 0) +
            " numbers, expected 75 (BODY_25) or 54 (COCO-18)";
      return false;
    }
    if (!pose.empty()) {
      json first = json::array();
      for (int i = 0; i < 24; ++i) first.push_back(pose[i]);  // points 0–7 agree in BODY_25 and COCO-18
      if (!read_points(first, 8, d.xy.data(), d.c.data(), 0, why, "pose_keypoints_2d")) return false;
    }
    if (!read_points(p.contains("hand_right_keypoints_2d") ? p["hand_right_keypoints_2d"] : empty, 21, d.xy.data(),
                     d.c.data(), 8, why, "hand_right_keypoints_2d") ||
        !read_points(p.contains("hand_left_keypoints_2d") ? p["hand_left_keypoints_2d"] : empty, 21, d.xy.data(),
                     d.c.data(), 29, why, "hand_left_keypoints_2d"))
      return false;
    people.push_back(d);
  }
  return true;
}

std::vector<std::string> take_folders(const std::string& input) {
  if (fs::is_regular_file(fs::path(input) / "take.json")) return {input};
  if (!fs::is_directory(input)) throw InvalidInput(input + ": no such take folder");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(input))
    if (e.is_directory() && fs::is_regular_file(e.path() / "take.json")) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InvalidInput(input + ": neither a take (no take.json) nor a folder of takes");
  return out;
}

std::array<float, 16> reference_pose(const std::string& take_dir) {
  IngestOptions o;
  const Frames fr = read_frames(read_sidecar(take_dir), o);
  std::vector<char> use(fr.chosen.size());
  for (size_t k = 0; k < use.size(); ++k) use[k] = fr.drop[k].empty();
  const auto m = median_body(fr.chosen, use);
  for (float v : m)
    if (!std::isfinite(v)) throw InvalidInput(take_dir + ": the reference take has no frame with every body point");
  return m;
}

std::string IngestReport::to_json() const {
  json j;
  j["frames"] = frames, j["kept"] = kept, j["hours_kept"] = hours_kept, j["dropped"] = dropped;
  for (const TakeReport& t : takes)
    j["takes"].push_back({{"path", t.path}, {"frames", t.frames}, {"kept", t.kept}, {"sequences", t.sequences},
                          {"several_people", t.several_people}, {"dropped", t.dropped}, {"alignment", t.alignment},
                          {"seconds_kept", t.seconds_kept}});
  return j.dump(2, ' ', false, json::error_handler_t::replace);  // take paths need not be UTF-8
}

train::Dataset ingest(const std::vector<std::string>& inputs, const std::array<float, 16>& reference,
                      const IngestOptions& o, IngestReport& report) {
  if (o.upsample != 4 && o.upsample != 2) throw InvalidInput("option --upsample: " + std::to_string(o.upsample) + " is not 2 or 4");
  std::vector<std::string> takes;
  for (const std::string& in : inputs)
    for (const std::string& t : take_folders(in)) takes.push_back(t);
  train::Dataset data;
  std::set<std::string> names;  // of the takes so far: two "take" folders must not write one take_000
  for (const std::string& take : takes) {
    const std::string take_name = unique_name(valid_utf8(fs::path(take).filename().string()), names);
    const Sidecar side = read_sidecar(take);
    if (data.instrument.empty()) data.instrument = side.instrument;
    // The semitone set spans the instrument's range: the first take's instrument decides.
    data.features = features::named(o.features, data.instrument.empty() ? "piano" : data.instrument);
    const int dim = data.features.dim();
    Frames fr = read_frames(side, o);
    const int64_t n = static_cast<int64_t>(fr.chosen.size());
    TakeReport tr;
    tr.path = take, tr.frames = n, tr.several_people = fr.several;

    // Runs of kept frames; short ones are dropped as well.
    const int64_t min_len = std::max<int64_t>(2, static_cast<int64_t>(std::ceil(o.min_segment_seconds * side.fps)));
    std::vector<std::pair<int64_t, int64_t>> runs;
    for (int64_t k = 0; k < n;) {
      if (!fr.drop[k].empty()) {
        ++k;
        continue;
      }
      int64_t e = k;
      while (e < n && fr.drop[e].empty()) ++e;
      if (e - k >= min_len) runs.push_back({k, e});
      else
        for (int64_t q = k; q < e; ++q) fr.drop[q] = "short_segment";
      k = e;
    }
    for (int64_t k = 0; k < n; ++k)
      if (!fr.drop[k].empty()) ++tr.dropped[fr.drop[k]];

    // Alignment of the whole take to the reference.
    std::vector<char> use(n);
    for (int64_t k = 0; k < n; ++k) use[k] = fr.drop[k].empty();
    const auto med = median_body(fr.chosen, use);
    Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
    Eigen::Vector2d t = Eigen::Vector2d::Zero();
    double scale = 1;
    {
      Eigen::Matrix<double, 2, Eigen::Dynamic> src(2, 8), dst(2, 8);
      int m = 0;
      for (int i : {0, 1, 2, 5})  // the head, neck and shoulders: the arms move with the music
        if (std::isfinite(med[2 * i]) && std::isfinite(reference[2 * i])) {
          src.col(m) << med[2 * i], med[2 * i + 1];
          dst.col(m) << reference[2 * i], reference[2 * i + 1];
          ++m;
        }
      if (m >= 3) {
        const Eigen::Matrix3d T = Eigen::umeyama(src.leftCols(m), dst.leftCols(m), true);
        const Eigen::Matrix2d A = T.topLeftCorner<2, 2>();
        scale = std::sqrt(std::abs(A.determinant()));
        R = A / scale;
        t = T.topRightCorner<2, 1>();
      }
    }
    tr.alignment = {scale, std::atan2(R(1, 0), R(0, 0)), t.x(), t.y()};
    // Coordinates in the 1920 × 1080 reference frame.
    auto aligned = [&](int64_t k, int i) {
      const Eigen::Vector2d p(fr.chosen[k].xy[2 * i], fr.chosen[k].xy[2 * i + 1]);
      return Eigen::Vector2d(scale * (R * p) + t);
    };

    if (!runs.empty()) {
      const Audio audio = load_audio(side.audio.string());
      const pipeline::Features features =
          pipeline::compute_features(data.features, audio.samples, o.threads, side.audio.string());
      const std::vector<float>& feats = features.values;
      const int64_t nf = features.steps;
      const double ratio = 96.0 / side.fps;  // steps per video frame
      int seg = 0;
      for (auto [a, e] : runs) {
        // Steps whose time lies within [frame a, frame e − 1].
        const int64_t s0 = static_cast<int64_t>(std::ceil(a * ratio - 1e-9));
        const int64_t s1 = std::min<int64_t>(nf - 1, static_cast<int64_t>(std::floor((e - 1) * ratio + 1e-9)));
        if (s1 - s0 + 1 < 2) continue;
        train::Sequence q;
        char name[32];
        std::snprintf(name, sizeof name, "_%03d", seg++);
        q.name = take_name + name;
        q.steps = s1 - s0 + 1;
        q.features.assign(feats.begin() + s0 * dim, feats.begin() + (s1 + 1) * dim);
        q.keypoints.resize(size_t(q.steps) * 100);
        for (int64_t s = s0; s <= s1; ++s) {
          double pos = s / ratio;  // video frame (fractional)
          if (o.upsample == 2) pos = std::floor(s / 2.0) * 2.0 / ratio;
          const int64_t f0 = std::min<int64_t>(static_cast<int64_t>(std::floor(pos)), e - 1);
          const int64_t f1 = std::min<int64_t>(f0 + 1, e - 1);
          const double w = std::clamp(pos - f0, 0.0, 1.0);
          for (int i = 0; i < 50; ++i) {
            const Eigen::Vector2d v = (1 - w) * aligned(f0, i) + w * aligned(f1, i);
            q.keypoints[(s - s0) * 100 + 2 * i] = static_cast<float>(v.x());
            q.keypoints[(s - s0) * 100 + 2 * i + 1] = static_cast<float>(v.y());
          }
        }
        q.test = (o.split.empty() ? side.split : o.split) == "test";
        q.piece = valid_utf8(side.piece);
        tr.seconds_kept += q.steps / 96.0;
        data.sequences.push_back(std::move(q));
        ++tr.sequences;
      }
    }
    for (int64_t k = 0; k < n; ++k) tr.kept += fr.drop[k].empty();
    report.frames += tr.frames, report.kept += tr.kept, report.hours_kept += tr.seconds_kept / 3600;
    for (auto& [r, c] : tr.dropped) report.dropped[r] += c;
    report.takes.push_back(tr);
  }
  if (data.sequences.empty())
    throw InvalidInput("no usable frames in " + std::to_string(takes.size()) + " take(s): every frame was dropped (" +
                       json(report.dropped).dump() + ")");
  return data;
}

}  // namespace a2b::dataset
