#include "synth/take.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"

namespace a2b::synth {

namespace {

void append_array(std::string& out, const float* v, int n) {
  out += '[';
  char b[48];
  for (int i = 0; i < n; ++i) {
    // Coordinates to 1/1000 px, confidences to 1e-4, as OpenPose prints them.
    const int len = (i % 3 == 2) ? std::snprintf(b, sizeof b, "%.4f", v[i]) : std::snprintf(b, sizeof b, "%.3f", v[i]);
    if (i) out += ',';
    out.append(b, len);
  }
  out += ']';
}

}  // namespace

std::string openpose_json(const std::vector<Person>& people) {
  std::string out = "{\"version\":1.3,\"people\":[";
  for (size_t i = 0; i < people.size(); ++i) {
    if (i) out += ',';
    out += "{\"person_id\":[-1],\"pose_keypoints_2d\":";
    append_array(out, people[i].pose.data(), kBody25 * 3);
    out += ",\"face_keypoints_2d\":[],\"hand_left_keypoints_2d\":";
    append_array(out, people[i].left.data(), kHandPoints * 3);
    out += ",\"hand_right_keypoints_2d\":";
    append_array(out, people[i].right.data(), kHandPoints * 3);
    out += ",\"pose_keypoints_3d\":[],\"face_keypoints_3d\":[],\"hand_left_keypoints_3d\":[],\"hand_right_keypoints_3d\":[]}";
  }
  out += "]}\n";
  return out;
}

void write_openpose_folder(const std::string& dir, const std::string& folder, const std::string& stem,
                           const Performance& perf) {
  namespace fs = std::filesystem;
  const fs::path final_path = fs::path(dir) / folder;
  const fs::path temp = fs::path(dir) / ("." + folder + ".tmp-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(temp, ec);
  if (!fs::create_directories(temp, ec) && ec)
    throw InvalidInput(temp.string() + ": cannot create the folder (" + ec.message() + ")");
  char name[64];
  for (size_t k = 0; k < perf.frames.size(); ++k) {
    std::snprintf(name, sizeof name, "_%012zu_keypoints.json", k);
    const fs::path p = temp / (stem + name);
    std::ofstream out(p, std::ios::binary);
    const std::string text = openpose_json(perf.frames[k]);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) {
      fs::remove_all(temp, ec);
      throw InvalidInput(p.string() + ": cannot write the file");
    }
  }
  fs::remove_all(final_path, ec);
  fs::rename(temp, final_path, ec);
  if (ec) {
    fs::remove_all(temp, ec);
    throw InvalidInput(final_path.string() + ": cannot rename the finished folder into place");
  }
}

Performance write_take(const std::string& out, const Score& played, const TakeOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) throw InvalidInput(out + ": cannot create the output folder");
  fs::remove(fs::path(out) / kTakeSidecar, ec);  // the take is complete only when its sidecar is back
  Score score = played;
  RenderOptions render = o.render;
  PerformerOptions performer = o.performer;
  if (o.lead_seconds > 0) {
    score.delay(o.lead_seconds);
    render.tail_seconds = std::max(render.tail_seconds, o.lead_seconds + 0.5);  // the audio outlasts the frames
    performer.tail_seconds = std::max(performer.tail_seconds, o.lead_seconds);
  }
  const std::vector<float> audio = render_score(score, render);
  Performance perf = perform(score, performer);
  const CorruptionOptions& co = o.corruption;
  if (co.any()) corrupt(perf, co);
  write_wav((fs::path(out) / "audio.wav").string(), audio, render.sample_rate);
  write_midi((fs::path(out) / "score.mid").string(), score);
  write_openpose_folder(out, "pose", "frame", perf);
  nlohmann::json j = {{"format", "a2b-take"},
                      {"version", 1},
                      {"image_width", perf.width},
                      {"image_height", perf.height},
                      {"fps", perf.fps},
                      {"audio", "audio.wav"},
                      {"instrument", instrument_name(score.instrument)},
                      {"keypoints", "pose"},
                      {"keypoint_scale", "pixels"},
                      {"frames", perf.frames.size()},
                      {"split", o.split},
                      {"score", "score.mid"},
                      {"source", score.source},
                      {"piece", score.piece},
                      {"notes", score.notes.size()},
                      {"duration_seconds", score.duration()},
                      {"lead_seconds", o.lead_seconds},
                      {"render", nlohmann::json::parse(render.to_json())},
                      {"camera", perf.camera},
                      {"corruption",
                       {{"jitter_px", co.jitter_px},
                        {"missing_hands", co.missing_hand_rate},
                        {"wrong_person", co.wrong_person_rate},
                        {"extra_person", co.extra_person_rate},
                        {"low_confidence", co.low_confidence_rate}}}};
  AtomicFile side((fs::path(out) / kTakeSidecar).string());
  side.write(j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");  // paths need not be UTF-8
  side.commit();
  return perf;
}

}  // namespace a2b::synth
