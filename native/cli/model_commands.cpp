// a2b predict, a2b model info and a2b model pair: the model stage from the shell.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "audio/audio.h"
#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/model_check.h"
#include "common/atomic_file.h"
#include "common/atomic_folder.h"
#include "common/error.h"
#include "common/npy.h"
#include "model/model.h"
#include "pipeline/pipeline.h"

namespace a2b::cli {
namespace {

// One OpenPose JSON per 24 fps frame: frame k is 96 Hz step 4k. a2b's
// keypoints 0–7 are BODY_25 0–7, 8–28 the right hand, 29–49 the left hand;
// the BODY_25 points a2b does not predict get (0, 0, 0). `dir` exists (an
// AtomicFolder's temporary).
void write_openpose(const std::string& dir, const std::string& stem, const std::vector<float>& k, int64_t T) {
  namespace fs = std::filesystem;
  auto point = [&](std::string& s, const float* p, bool present) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%.3f,%.3f,%d", s.empty() || s.back() == '[' ? "" : ",", present ? p[0] : 0.0f,
                  present ? p[1] : 0.0f, present ? 1 : 0);
    s += buf;
  };
  // Render everything first, so that nothing is written unless all is ready.
  std::vector<std::pair<std::string, std::string>> files;
  for (int64_t f = 0; 4 * f < T; ++f) {
    const float* pose = k.data() + 4 * f * kKeypointDim;
    std::string body = "[", right = "[", left = "[";
    for (int i = 0; i < 25; ++i) point(body, pose + 2 * (i < 8 ? i : 0), i < 8);
    for (int i = 8; i <= 28; ++i) point(right, pose + 2 * i, true);
    for (int i = 29; i <= 49; ++i) point(left, pose + 2 * i, true);
    char name[64];
    std::snprintf(name, sizeof name, "_%012lld_keypoints.json", static_cast<long long>(f));
    files.emplace_back((fs::path(dir) / (stem + name)).string(),
                       "{\"version\":1.3,\"people\":[{\"person_id\":[-1],\"pose_keypoints_2d\":" + body +
                           "],\"face_keypoints_2d\":[],\"hand_left_keypoints_2d\":" + left +
                           "],\"hand_right_keypoints_2d\":" + right + "]}]}\n");
  }
  for (const auto& [path, text] : files) {
    AtomicFile out(path);
    out.write(text);
    out.commit();
  }
}

int run_predict(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"--model", "-o", "--output", "--format", "--threads"});
  if (args.positional().size() != 1)
    throw InvalidInput("a2b predict takes one audio file, got " + std::to_string(args.positional().size()));
  const std::string in = args.positional()[0];
  const std::string model_path = args.get("--model");
  if (model_path.empty()) throw InvalidInput("a2b predict needs a model: --model FILE.safetensors");
  const std::string out = args.get("-o", args.get("--output"));
  const std::string format = args.choice("--format", "npy", {"npy", "openpose"});
  if (out.empty())
    throw InvalidInput(format == "npy" ? "a2b predict needs an output file: -o OUT.npy"
                                       : "a2b predict --format openpose needs an output folder: -o DIR");
  InferenceOptions options;
  options.threads = static_cast<int>(args.number("--threads", 1, 1, 256));
  check_outputs({in, model_path}, {{"-o", out, format == "npy" ? Output::kFile : Output::kReplacedFolder}});
  // An OpenPose folder is replaced whole: no frame of a longer earlier run stays.
  std::unique_ptr<AtomicFolder> folder;
  if (format == "openpose") folder = std::make_unique<AtomicFolder>(out, "_keypoints.json");

  const Model model = load_model(model_path);  // a bad model fails before the audio is decoded
  check_model_instrument(model_path, "");
  const pipeline::KeypointStream stream = pipeline::predict(model, in, options.threads);
  for (const std::string& w : stream.warnings) std::fprintf(stderr, "a2b: warning: %s\n", w.c_str());
  const int64_t T = stream.steps;
  const std::vector<float>& keypoints = stream.keypoints;
  if (format == "npy") {
    write_npy(out, keypoints.data(), {static_cast<size_t>(T), kNumKeypoints, 2});
    std::fprintf(stderr, "a2b: %s: %lld steps at 96 Hz -> %s [%lld, 50, 2]\n", in.c_str(), static_cast<long long>(T),
                 out.c_str(), static_cast<long long>(T));
  } else {
    const std::string stem = std::filesystem::path(in).stem().string();
    write_openpose(folder->temp_path(), stem, keypoints, T);
    folder->commit();
    std::fprintf(stderr, "a2b: %s: %lld frames at 24 fps -> %s/\n", in.c_str(), static_cast<long long>((T + 3) / 4),
                 out.c_str());
  }
  return 0;
}

void print_network(const char* label, const Model& m) {
  if (m.net.bidirectional)
    std::printf("%-17s bidirectional LSTM %d -> 2 x %d -> Linear %d (PCA coefficients)\n", label, m.net.input,
                m.net.hidden, m.k());
  else
    std::printf("%-17s LSTM %d -> %d -> Linear %d (PCA coefficients; causal)\n", label, m.net.input, m.net.hidden,
                m.k());
  std::printf("%-17s %d steps (%.1f ms at 96 Hz)\n", "delay", m.delay_steps, m.delay_steps * 1000.0 / 96);
}

// --ignore-keys: "none", or MIDI numbers separated by commas (any order), as the hearing's
// ignored_keys; absent, the hearing's own (chosen with the shipped templates).
std::vector<int> ignored_keys_option(const Args& args) {
  if (!args.has("--ignore-keys")) return features::HearingOptions{}.ignored_keys;
  const std::string text = args.get("--ignore-keys");
  std::vector<int> keys;
  if (text != "none") {
    size_t start = 0;
    while (start <= text.size()) {
      const size_t comma = std::min(text.find(',', start), text.size());
      const std::string item = text.substr(start, comma - start);
      char* end = nullptr;
      const long key = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || key < 0 || key > 127)
        throw InvalidInput("--ignore-keys " + text + ": expected 'none' or MIDI numbers 0..127 separated by commas");
      keys.push_back(int(key));
      start = comma + 1;
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

// a2b model pair MFCC NOTES --key-templates W.npy -o OUT: the two networks of a pair in one file.
int run_pair(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"--key-templates", "-o", "--output", "--ignore-keys"});
  const auto& p = args.positional();
  const std::string templates_path = args.get("--key-templates"), out = args.get("-o", args.get("--output"));
  if (p.size() != 2 || templates_path.empty() || out.empty())
    throw InvalidInput("usage: a2b model pair MFCC.safetensors NOTES.safetensors --key-templates W.npy -o PAIR.safetensors "
                       "[--ignore-keys none|K,K,...]");
  check_extension("-o", out, {".safetensors"});
  features::HearingOptions hearing;
  hearing.ignored_keys = ignored_keys_option(args);
  check_outputs({p[0], p[1], templates_path}, {{"-o", out, Output::kFile}});
  const Model mfcc = load_model(p[0]), notes = load_model(p[1]);
  const NpyArray w = read_npy(templates_path);
  if (w.shape.size() != 2) throw InvalidInput(templates_path + ": key templates must be a 2-D array [keys, components]");
  features::KeyTemplates templates;
  templates.bands = int(w.shape[0]), templates.components = int(w.shape[1]), templates.w = w.data;
  Model pair;
  try {
    pair = make_pair(mfcc, notes, templates, hearing);
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    throw InvalidInput(what.rfind("key templates", 0) == 0 ? templates_path + ": " + what : what);
  }
  pair.metadata["listener_file"] = std::filesystem::path(p[1]).filename().string();
  pair.metadata["key_templates_file"] = std::filesystem::path(templates_path).filename().string();
  save_model(out, pair);
  std::fprintf(stderr, "a2b: model pair: %s + %s (hearing through %s) -> %s\n", p[0].c_str(), p[1].c_str(),
               templates_path.c_str(), out.c_str());
  return 0;
}

int run_model(const std::vector<std::string>& argv) {
  if (argv.size() >= 1 && argv[0] == "pair") return run_pair({argv.begin() + 1, argv.end()});
  Args args(argv, {}, {});
  const auto& p = args.positional();
  if (p.size() != 2 || p[0] != "info")
    throw InvalidInput("usage: a2b model info FILE.safetensors | a2b model pair MFCC NOTES --key-templates W.npy -o OUT");
  const Model m = load_model(p[1]);
  std::printf("file              %s\n", m.path.c_str());
  print_network("network", m);
  std::printf("output scale      %s\n", m.shared_output_std ? "one shared std [1]" : "per coefficient [k]");
  if (m.listener) {
    print_network("listener", m.listener->model);
    std::printf("%-17s %d keys x %d components\n", "key templates", m.listener->templates.bands,
                m.listener->templates.components);
  }
  for (const auto& [key, value] : m.metadata) std::printf("%-17s %s\n", key.c_str(), value.c_str());
  return 0;
}

const Command predict_command{
    "predict", "AUDIO --model FILE -o OUT.npy | --format openpose -o DIR [--threads N]",
    "keypoints [T, 50, 2] at 96 Hz in pixels (1920x1080), or one OpenPose JSON per 24 fps frame", &run_predict};
const Command model_command{"model",
                            "info FILE | pair MFCC.safetensors NOTES.safetensors --key-templates W.npy -o PAIR.safetensors "
                            "[--ignore-keys none|K,K,...]",
                            "the network size and metadata of a model file; or a piano pair: the mean of an MFCC-28 "
                            "model and a notes-by-hand model that hears notes through key templates "
                            "(scripts/nmf_probe.py learn), deaf to the keys --ignore-keys names (MIDI; default: "
                            "the 11 the shipped templates mostly mishear, features/heard_notes.h)",
                            &run_model};

}  // namespace
}  // namespace a2b::cli
