// a2b info and a2b features: the audio and feature stages from the shell.
#include <cstdio>
#include <string>
#include <vector>

#include "audio/audio.h"
#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/npy.h"
#include "common/utf8.h"
#include "common/version.h"
#include "features/feature_set.h"
#include "pipeline/pipeline.h"

namespace a2b::cli {
namespace {

std::string one_input(const Args& args, const std::string& command) {
  if (args.positional().size() != 1)
    throw InvalidInput("a2b " + command + " takes one input file, got " +
                       std::to_string(args.positional().size()));
  return args.positional()[0];
}

int run_info(const std::vector<std::string>& argv) {
  Args args(argv, {}, {});
  const std::string path = one_input(args, "info");
  const AudioInfo info = probe_audio(path);
  std::printf("file      %s\n", path.c_str());
  std::printf("format    %s, %s\n", info.format.c_str(), info.subtype.c_str());
  std::printf("rate      %d Hz\n", info.sample_rate);
  std::printf("channels  %d\n", info.channels);
  std::printf("duration  %.3f s (%lld frames)\n", info.seconds(), static_cast<long long>(info.frames));
  return 0;
}

int run_features(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"-o", "--output", "--threads", "--features", "--instrument"});
  const std::string in = one_input(args, "features");
  const std::string out = args.get("-o", args.get("--output"));
  if (out.empty()) throw InvalidInput("a2b features needs an output file: -o OUT.npy");
  const int threads = static_cast<int>(args.number("--threads", 1, 1, 256));
  const std::string instrument = args.choice("--instrument", "piano", {"piano", "violin"});
  const features::FeatureSpec spec = features::named(args.get("--features", "mfcc28"), instrument);
  check_outputs({in}, {{"-o", out}, {"-o", out + ".json"}});

  AudioOptions audio_options;
  const Audio audio = load_audio(in, audio_options);
  for (const std::string& w : audio.warnings) std::fprintf(stderr, "a2b: warning: %s\n", w.c_str());
  const std::vector<float> features = pipeline::compute_features(spec, audio.samples, threads, in).values;
  const size_t frames = features.size() / spec.dim();

  char loudness[256];
  std::snprintf(loudness, sizeof loudness,
                "{\"target_rms\": %.17g, \"source_rms\": %.17g, \"gain\": %.17g, \"resampler\": \"%s\"}",
                audio_options.target_rms, audio.source_rms, audio.gain,
                audio.info.sample_rate == audio_options.sample_rate
                    ? "none"
                    : resampler_name(resampler_for(audio.info.sample_rate, audio_options.sample_rate,
                                                   audio_options.passband_hz)));
  const std::string sidecar = std::string("{\n  \"a2b_version\": \"") + A2B_VERSION + "\",\n  \"source\": " +
                              json_string(in) + ",\n  \"frames\": " + std::to_string(frames) + ",\n  \"" +
                              (spec.kind == features::Kind::mfcc28 ? "mfcc" : "features") + "\": " + spec.to_json() +
                              ",\n  \"loudness\": " + loudness + "\n}\n";
  // Both outputs are complete before either is renamed into place.
  AtomicFile meta(out + ".json");
  meta.write(sidecar);
  write_npy(out, features.data(), {frames, static_cast<size_t>(spec.dim())});
  meta.commit();
  std::fprintf(stderr, "a2b: %s: %zu frames x %d features -> %s\n", in.c_str(), frames, spec.dim(), out.c_str());
  return 0;
}

const Command info_command{"info", "IN", "format, sample rate, channels and duration of an audio file", &run_info};
const Command features_command{
    "features", "IN -o OUT.npy [--features mfcc28|semitone|semitone-relative|mfcc28+semitone] [--instrument piano|violin] [--threads N]",
    "MFCC-28 (or the semitone set of the instrument's range, or both side by side) at 96 Hz as float32 [T, D]; "
    "the parameters go to "
    "OUT.npy.json", &run_features};

}  // namespace
}  // namespace a2b::cli
