// a2b bake: the main job. A recording in, an animated performer out (GLB/glTF),
// with a progress bar when stderr is a terminal; several recordings baked in
// parallel (bake_batch.h); the keys on every frame or reduced (export/keys.h).
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/bake_batch.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/model_check.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "pipeline/bake.h"

namespace a2b::cli {
namespace {

namespace fs = std::filesystem;

// rigs/ and models/ are looked for beside the working directory and above the
// a2b program (build trees sit in the repository), then in $A2B_ROOT.
std::vector<fs::path> roots() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("A2B_ROOT")) out.emplace_back(env);
  out.push_back(fs::current_path());
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) out.push_back(p);
  return out;
}

std::string find_data(const std::string& relative) {
  for (const fs::path& r : roots())
    if (fs::exists(r / relative)) return (r / relative).string();
  return "";
}

// The key options (docs/guide-cli.md): without --reduce-keys, a LINEAR key on every frame.
exporter::ClipKeys key_options(const Args& args) {
  exporter::ClipKeys keys;
  keys.reduce = args.has("--reduce-keys");
  for (const char* option : {"--interpolation", "--keys-on", "--keep-constant"})
    if (!keys.reduce && args.has(option))
      throw InvalidInput(std::string("option ") + option + " shapes reduced keys; add --reduce-keys DEGREES");
  motion::KeyReductionOptions& r = keys.reduction;
  r.tolerance_degrees = args.number("--reduce-keys", 0.5, 0, 90);
  r.bezier = args.choice("--interpolation", "bezier", {"bezier", "linear"}) == "bezier";
  r.step = args.choice("--keys-on", "ones", {"ones", "twos"}) == "twos" ? 2 : 1;
  r.drop_constant = !args.has("--keep-constant");
  return keys;
}

// Where each input's GLB goes: -o for one input; else <stem>.glb in
// --output-folder (or the working folder). Two inputs may not share one.
std::vector<std::string> output_paths(const Args& args, const std::vector<std::string>& inputs) {
  const std::string single = args.get("-o", args.get("--output"));
  if (!single.empty() && inputs.size() > 1)
    throw InvalidInput("-o names one output but " + std::to_string(inputs.size()) +
                       " inputs were given; use --output-folder DIR (each input becomes DIR/<name>.glb)");
  if (!single.empty() && args.has("--output-folder"))
    throw InvalidInput("give -o or --output-folder, not both");
  const std::string folder = args.get("--output-folder");
  if (args.has("--output-folder") && !fs::is_directory(folder))
    throw InvalidInput("--output-folder " + folder + ": no such folder");
  std::vector<std::string> outputs;
  std::map<fs::path, size_t> taken;  // output (absolute, normalised) -> its input
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::string name = fs::path(inputs[i]).stem().string() + ".glb";
    outputs.push_back(!single.empty() ? single : folder.empty() ? name : (fs::path(folder) / name).string());
    const auto [it, added] = taken.emplace(fs::absolute(outputs[i]).lexically_normal(), i);
    if (!added)
      throw InvalidInput("inputs " + inputs[it->second] + " and " + inputs[i] + " would both be baked to " + outputs[i] +
                         "; rename one or bake them into different folders");
  }
  return outputs;
}

int run_bake(const std::vector<std::string>& argv) {
  Args args(argv, {"--keep-constant", "--quiet"},
            {"--instrument", "-o", "--output", "--output-folder", "--fps", "--model", "--smoothing", "--keypoints-out",
             "--keypoints", "--rig", "--threads", "--jobs", "--reduce-keys", "--interpolation", "--keys-on", "--bow"});
  const std::vector<std::string>& inputs = args.positional();
  if (inputs.empty()) throw InvalidInput("a2b bake takes one or more audio files, got none");
  BakeOptions o;
  if (!args.has("--instrument")) throw InvalidInput("a2b bake needs --instrument piano or --instrument violin");
  const std::string instrument = args.choice("--instrument", "", {"piano", "violin"});
  o.fps = args.number("--fps", 24, 23.976, 120);
  o.threads = static_cast<int>(args.number("--threads", 1, 1, 256));
  const int jobs = static_cast<int>(args.number("--jobs", default_parallel_bakes(inputs.size(), o.threads), 1, 256));
  o.smoothing_hz = smoothing_option(args, 6);
  o.keys = key_options(args);
  o.keypoints_out = args.get("--keypoints-out");
  o.keypoints_in = args.get("--keypoints");
  // The violin's bow: planned from the sound for a model's keypoints, where
  // given keypoints (a tracked performance) put it.
  o.bow_from_sound =
      args.choice("--bow", o.keypoints_in.empty() ? "sound" : "keypoints", {"sound", "keypoints"}) == "sound";
  if (inputs.size() > 1 && (!o.keypoints_out.empty() || !o.keypoints_in.empty()))
    throw InvalidInput(std::string(o.keypoints_in.empty() ? "--keypoints-out" : "--keypoints") +
                       " names one stream; it takes one input, got " + std::to_string(inputs.size()));

  const std::string performer = instrument == "piano" ? "pianist" : "violinist";
  o.rig = args.get("--rig");
  if (o.rig.empty()) {
    o.rig = find_data("rigs/" + performer + ".json");
    if (o.rig.empty()) throw InvalidInput("rigs/" + performer + ".json was not found; pass --rig FILE.json");
  }
  if (o.keypoints_in.empty()) {
    o.model = args.get("--model");
    if (o.model.empty()) {
      o.model = find_data("models/" + instrument + ".safetensors");
      if (o.model.empty())
        throw InvalidInput("no model for the " + instrument + ": models/" + instrument +
                           ".safetensors was not found beside the working folder, the a2b program or $A2B_ROOT; pass one with --model FILE.safetensors (a2b train makes one)");
    }
  }

  // Every output is checked before the first bake starts.
  const std::vector<std::string> outputs = output_paths(args, inputs);
  std::vector<std::string> read = {o.model, o.rig, o.keypoints_in};
  std::vector<Output> written = {{"--keypoints-out", o.keypoints_out}};
  for (size_t i = 0; i < inputs.size(); ++i) {
    check_extension("-o", outputs[i], {".glb", ".gltf"});
    read.push_back(inputs[i]);
    written.push_back({"-o", outputs[i]});
  }
  check_outputs(read, written);
  if (!o.model.empty()) check_model_instrument(o.model, instrument);
  std::vector<BakeOptions> bakes;
  for (size_t i = 0; i < inputs.size(); ++i) {
    bakes.push_back(o);
    bakes.back().audio = inputs[i];
    bakes.back().output = outputs[i];
    remove_stale_temp_files(outputs[i]);  // a killed bake's partial GLB
  }
  return run_bakes(bakes, jobs, args.has("--quiet"));
}

const Command bake_command{
    "bake",
    "AUDIO... --instrument piano|violin [-o OUT.glb|.gltf | --output-folder DIR] [--jobs N] [--quiet] [--fps 24] "
    "[--model FILE] [--smoothing HZ|none] [--bow sound|keypoints] [--reduce-keys DEGREES [--interpolation bezier|linear] [--keys-on "
    "ones|twos] [--keep-constant]] [--keypoints-out K.npy] [--keypoints K.npy] [--rig FILE] [--threads N]",
    "the main job: recordings in, animated performers with their instruments out (glTF 2.0)", &run_bake};

}  // namespace
}  // namespace a2b::cli
