// a2b bake: the main job. A recording in, an animated performer out (GLB/glTF),
// with a progress bar when stderr is a terminal.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/model_check.h"
#include "cli/output_folder.h"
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

int run_bake(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"--instrument", "-o", "--output", "--fps", "--model", "--smoothing", "--keypoints-out",
                       "--keypoints", "--rig", "--threads"});
  if (args.positional().size() != 1)
    throw InvalidInput("a2b bake takes one audio file, got " + std::to_string(args.positional().size()));
  BakeOptions o;
  o.audio = args.positional()[0];
  const std::string instrument = args.get("--instrument");
  if (instrument.empty()) throw InvalidInput("a2b bake needs --instrument piano or --instrument violin");
  if (instrument != "piano" && instrument != "violin")
    throw InvalidInput("option --instrument: '" + instrument + "' is not one of piano, violin");
  o.fps = args.number("--fps", 24, 23.976, 120);
  o.threads = static_cast<int>(args.number("--threads", 1, 1, 256));
  const std::string smoothing = args.get("--smoothing", "6");
  if (smoothing == "none" || smoothing == "off")
    o.smoothing_hz = 0;
  else  // 0 is not "none" (say none); far below 0.5 Hz the filter's padding outgrows any clip and freezes it
    o.smoothing_hz = args.number("--smoothing", 6, 0.5, 43.2);
  o.keypoints_out = args.get("--keypoints-out");
  o.keypoints_in = args.get("--keypoints");
  o.output = args.get("-o", args.get("--output"));
  if (o.output.empty()) o.output = fs::path(o.audio).stem().string() + ".glb";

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

  const bool tty = isatty(fileno(stderr));
  int last = -1;
  auto progress = [&](double f, const char* stage) {
    if (!tty) return;
    const int pct = static_cast<int>(std::lround(100 * f));
    if (pct == last) return;
    last = pct;
    const int width = 30, fill = pct * width / 100;
    std::fprintf(stderr, "\r[%s%s] %3d%% %-9s", std::string(fill, '#').c_str(), std::string(width - fill, ' ').c_str(),
                 pct, stage);
    std::fflush(stderr);
  };
  check_extension("-o", o.output, {".glb", ".gltf"});
  check_outputs({o.audio, o.model, o.rig, o.keypoints_in}, {{"-o", o.output}, {"--keypoints-out", o.keypoints_out}});
  if (!o.model.empty()) check_model_instrument(o.model, instrument);
  remove_stale_temp_files(o.output);  // a killed bake's partial GLB
  OutputFiles outputs({o.output, o.keypoints_out});  // the keypoints are written first: a failure after removes them
  const BakeResult r = bake(o, progress);
  outputs.keep();
  if (tty) std::fprintf(stderr, "\n");
  for (const std::string& w : r.warnings) std::fprintf(stderr, "a2b: warning: %s\n", w.c_str());
  std::fprintf(stderr, "a2b: %s: %.2f s, %lld steps at 96 Hz -> %lld frames at %.3f fps, clip '%s' -> %s\n",
               o.audio.c_str(), r.audio_seconds, static_cast<long long>(r.steps), static_cast<long long>(r.frames), o.fps,
               r.clip.c_str(), o.output.c_str());
  return 0;
}

const Command bake_command{
    "bake",
    "AUDIO --instrument piano|violin [-o OUT.glb|.gltf] [--fps 24] [--model FILE] [--smoothing HZ|none] "
    "[--keypoints-out K.npy] [--keypoints K.npy] [--rig FILE] [--threads N]",
    "the main job: a recording in, an animated performer with its instrument out (glTF 2.0)", &run_bake};

}  // namespace
}  // namespace a2b::cli
