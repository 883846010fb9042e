// Benchmark (a program, not a test): `a2b bake` end to end on a generated
// 10-minute recording (44.1 kHz mono WAV) with a seeded LSTM-200 model of k = 15
// (no shipped values) for the rig's instrument (its feature set's range, so
// the violinist's semitone model hears 48 values as the shipped one does, the
// pianist's 90), one thread unless told; prints the best of three runs' real-time factor and each stage's share.
// `pair` (the pianist): the shipped piano model's kind (model/model.h, "A pair"), two such LSTMs, the second
// hearing notes through key templates of harmonics (scripts/nmf_probe.py's starting templates).
// Usage: bake_bench [RIG.json] [MINUTES] [mfcc28|semitone|pair] [causal|bidirectional] [THREADS]
//        (the model's feature set, default mfcc28; its LSTM, default causal; a2b bake --threads, default 1)
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "pipeline/bake.h"
#include "model/model.h"
#include "rig/rig.h"

int main(int argc, char** argv) {
  // As the a2b CLI does (native/cli/main.cpp, keep_freed_memory).
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const std::string here = __FILE__;
  const std::string root = here.substr(0, here.rfind("/bench/"));
  const std::string rig = argc > 1 ? argv[1] : root + "/rigs/pianist.json";
  const double minutes = argc > 2 ? std::atof(argv[2]) : 10.0;
  const std::string instrument = a2b::rig::load_rig(rig).instrument;
  const bool pair = argc > 3 && std::string(argv[3]) == "pair";
  const a2b::features::FeatureSpec spec = a2b::features::named(pair ? "mfcc28" : argc > 3 ? argv[3] : "mfcc28", instrument);
  const bool bidirectional = argc > 4 && std::string(argv[4]) == "bidirectional";
  const int threads = argc > 5 ? std::max(1, std::atoi(argv[5])) : 1;
  const std::string wav = "/tmp/a2b_bake_bench.wav", model_path = "/tmp/a2b_bake_bench.safetensors",
                    out = "/tmp/a2b_bake_bench.glb";
  const int rate = 44100;
  const int64_t n = static_cast<int64_t>(minutes * 60 * rate);
  {  // a tone sequence with noise, 16-bit PCM
    std::vector<int16_t> pcm(static_cast<size_t>(n));
    std::mt19937 g(1);
    std::normal_distribution<float> noise(0, 0.01f);
    for (int64_t i = 0; i < n; ++i) {
      const double t = double(i) / rate, f = 220 * std::pow(2.0, std::floor(std::fmod(t * 4, 24)) / 12);
      pcm[i] = static_cast<int16_t>(std::lround(8000 * (std::sin(2 * M_PI * f * t) + noise(g))));
    }
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<char*>(&v), 4); };
    auto u16 = [](uint16_t v) { return std::string(reinterpret_cast<char*>(&v), 2); };
    const uint32_t bytes = static_cast<uint32_t>(2 * n);
    std::string h = "RIFF" + u32(36 + bytes) + "WAVEfmt " + u32(16) + u16(1) + u16(1) + u32(rate) + u32(2 * rate) + u16(2) +
                    u16(16) + "data" + u32(bytes);
    a2b::AtomicFile f(wav);
    f.write(h);
    f.write(pcm.data(), bytes);
    f.commit();
  }
  // A seeded model with the paper's sizes, of features `f` (seed `seed`).
  auto seeded = [&](const a2b::features::FeatureSpec& f, uint64_t seed) {
    const int inputs = f.dim();
    a2b::Model m;
    m.features = f;
    m.net = a2b::Network::random(inputs, 200, 15, seed, bidirectional);
    m.input_mean.assign(inputs, 0.0f);
    m.input_std.assign(inputs, 5.0f);
    m.output_mean.assign(15, 0.0f);
    m.output_std.assign(15, 30.0f);
    std::mt19937 g(seed - 5);
    std::normal_distribution<float> nd(0, 0.1f);
    m.pca_mean.resize(100);
    for (int i = 0; i < 50; ++i) m.pca_mean[2 * i] = 960 + 200 * std::sin(i), m.pca_mean[2 * i + 1] = 540 + 150 * std::cos(i);
    m.pca_components.resize(15 * 100);
    for (float& c : m.pca_components) c = nd(g);
    m.delay_steps = bidirectional ? 0 : 2;
    m.metadata["instrument"] = instrument;
    m.prepare();
    return m;
  };
  if (pair) {
    a2b::features::KeyTemplates w;  // key k: 1 at its band, 1 / 2i at its i-th partial; 4 flat noise components
    w.bands = 88, w.components = 92;
    w.w.assign(88 * 92, 0.001f);
    const int partials[] = {12, 19, 24, 28, 31, 34, 36};
    for (int k = 0; k < 88; ++k) {
      w.w[k * 92 + k] += 1.0f;
      for (int i = 0; i < 7; ++i)
        if (k + partials[i] < 88) w.w[(k + partials[i]) * 92 + k] += 1.0f / (2 * (i + 1));
      for (int c = 88; c < 92; ++c) w.w[k * 92 + c] += 0.1f;
    }
    a2b::save_model(model_path, a2b::make_pair(seeded(spec, 7), seeded(a2b::features::named("notes-by-hand", instrument), 9), w));
  } else {
    a2b::save_model(model_path, seeded(spec, 7));
  }
  a2b::BakeOptions o;
  o.audio = wav;
  o.rig = rig;
  o.model = model_path;
  o.output = out;
  o.fps = 24;
  o.threads = threads;
  if (const char* k = std::getenv("A2B_BENCH_KEYPOINTS_OUT")) o.keypoints_out = k;  // for profiling the IK alone
  // The best of three runs, as the other benchmarks report: the first run
  // also pays for reading the WAV into the page cache.
  a2b::BakeResult r;
  double total = 1e300;
  for (int run = 0; run < 3; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    a2b::BakeResult result = a2b::bake(o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (seconds < total) total = seconds, r = std::move(result);
  }
  double stages = 0;
  for (const auto& s : r.stages) stages += s.seconds;
  std::printf("a2b bake benchmark: %.1f s of audio (%lld steps at 96 Hz, %lld frames at 24 fps), rig %s, %s features, "
              "%s LSTM, --threads %d\n",
              r.audio_seconds, static_cast<long long>(r.steps), static_cast<long long>(r.frames), rig.c_str(),
              pair ? "a pair of networks on mfcc28+semitone" : spec.name().c_str(), bidirectional ? "bidirectional" : "causal", threads);
  std::printf("total %.3f s, best of 3 (incl. rig and model loading) = %.0fx real time (target >= 500x)\n", total,
              r.audio_seconds / total);
  for (const auto& s : r.stages)
    std::printf("  %-10s %8.3f s  %5.1f %%  (%.0fx real time alone)\n", s.name, s.seconds, 100 * s.seconds / stages,
                r.audio_seconds / s.seconds);
  std::remove(wav.c_str());
  std::remove(model_path.c_str());
  return 0;
}
