// The semitone feature set (features/semitone.h) against an independent
// oracle: each checked frame recomputed here in double precision from the
// header's formulas — mirrored edges, DC removal, periodic Hann window, a
// direct DFT (no FFT) and triangular semitone bands built from the stated
// edges, not from the class's tables. Then what the set is for (a tone lights
// its own semitone, an onset raises the flux), threading, the feature record
// in model files and datasets, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "features/feature_set.h"
#include "features/semitone.h"
#include "model/model.h"
#include "train/dataset.h"

namespace a2b {
namespace {

constexpr double kRate = 44100;

std::vector<float> noisy_chord(double seconds, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<float> x(static_cast<size_t>(seconds * kRate));
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = i / kRate;
    double v = 0.05 + noise(rng);  // a DC offset the frames must remove
    for (double m : {45.0, 52.0, 61.0, 64.0, 88.0}) v += 0.1 * std::sin(2 * M_PI * midi_hz(m) * t + m);
    x[i] = static_cast<float>(v);
  }
  return x;
}

// Frame t of the header's definition, [S..., flux excluded, loudness], in double.
std::vector<double> oracle_frame(const std::vector<float>& x, const SemitoneOptions& o, int64_t t) {
  const int n = o.fft_size, nb = o.num_bands();
  const double hop = o.sample_rate / o.frame_rate, bin_hz = o.sample_rate / n;
  const int64_t start = static_cast<int64_t>(std::floor(t * hop - 0.5 * (n - 1) + 0.5));
  const int64_t N = static_cast<int64_t>(x.size());
  std::vector<double> frame(n);
  double mean = 0;
  for (int i = 0; i < n; ++i) {
    int64_t s = start + i;
    if (s < 0) s = -s - 1;
    if (s >= N) s = 2 * N - 1 - s;
    frame[i] = x[s] * o.input_scale;
    mean += frame[i] / n;
  }
  for (int i = 0; i < n; ++i) frame[i] = (frame[i] - mean) * (0.5 - 0.5 * std::cos(2 * M_PI * i / n));
  auto power = [&](int k) {
    std::complex<double> sum = 0;
    for (int i = 0; i < n; ++i) sum += frame[i] * std::polar(1.0, -2 * M_PI * double(k) * i / n);
    return std::norm(sum);
  };
  std::vector<double> out(nb + 1), cache(n / 2 + 1, -1);
  double total = 0;
  for (int b = 0; b < nb; ++b) {
    const double f0 = midi_hz(o.lowest_midi + b), lo = std::min(midi_hz(o.lowest_midi + b - 1), f0 - bin_hz),
                 hi = std::max(midi_hz(o.lowest_midi + b + 1), f0 + bin_hz);
    double e = 0, wsum = 0;
    for (int k = 0; k <= n / 2; ++k) {
      const double f = k * bin_hz;
      const double w = f <= lo || f >= hi ? 0 : f < f0 ? (f - lo) / (f0 - lo) : (hi - f) / (hi - f0);
      if (w <= 0) continue;
      if (cache[k] < 0) cache[k] = power(k);
      e += w * cache[k], wsum += w;
    }
    e /= wsum * n;
    out[b] = std::log1p(e);
    total += e;
  }
  out[nb] = std::log1p(total / nb);
  return out;
}

// Frame t as the set gives it: analysed frames from the oracle, the ones
// between interpolated linearly, the last ones holding the last analysed one.
std::vector<double> oracle_row(const std::vector<float>& x, const SemitoneOptions& o, int64_t t, int64_t frames) {
  const int64_t step = o.analysis_every, a = t / step * step, b = a + step;
  const std::vector<double> ra = oracle_frame(x, o, a);
  if (t == a || b >= frames) return ra;
  const std::vector<double> rb = oracle_frame(x, o, b);
  std::vector<double> r(ra.size());
  for (size_t j = 0; j < r.size(); ++j) r[j] = ra[j] + double(t - a) / step * (rb[j] - ra[j]);
  return r;
}

TEST(Semitone, MatchesDirectDftOracleAtEdgesAndInside) {
  const std::vector<float> x = noisy_chord(1.0, 3);
  for (const char* instrument : {"piano", "violin", "piano, every frame"}) {
    SemitoneOptions o = SemitoneOptions::for_instrument(instrument);
    if (std::string(instrument) == "piano, every frame") o.analysis_every = 1;
    const SemitoneSpectrum s(o);
    const std::vector<float> f = s.compute(x.data(), static_cast<int64_t>(x.size()));
    const int nb = o.num_bands(), dim = s.dim();
    ASSERT_EQ(f.size(), size_t(96) * dim);
    for (int64_t t : {0, 1, 2, 9, 10, 47, 94, 95}) {  // 0–10 and 94–95 read mirrored samples
      const std::vector<double> want = oracle_row(x, o, t, 96);
      for (int b = 0; b < nb; ++b)
        ASSERT_NEAR(f[t * dim + b], want[b], 2e-3) << instrument << " frame " << t << " band " << b;
      EXPECT_NEAR(f[t * dim + nb + 1], want[nb], 2e-3) << instrument << " loudness, frame " << t;
      if (t == 1 || t == 10 || t == 95) {  // flux: against the oracle's previous frame
        const std::vector<double> before = oracle_row(x, o, t - 1, 96);
        double rise = 0;
        for (int b = 0; b < nb; ++b) rise += std::max(0.0, want[b] - before[b]);
        EXPECT_NEAR(f[t * dim + nb], rise / nb, 2e-3) << instrument << " flux, frame " << t;
      }
    }
    EXPECT_EQ(f[nb], 0.f) << "the first frame has no previous one";
  }
}

TEST(Semitone, FrameCentresAreTheMfccs) {
  const SemitoneSpectrum s;
  EXPECT_EQ(s.dim(), 90);  // 88 keys + flux + loudness
  EXPECT_EQ(SemitoneSpectrum(SemitoneOptions::for_instrument("violin")).dim(), 48);
  EXPECT_EQ(s.num_frames(44100), 96);
  EXPECT_EQ(s.num_frames(459376), 1001);
  for (int64_t t : {int64_t(0), int64_t(7), int64_t(345600), int64_t(3455999)})
    EXPECT_LE(std::abs(s.window_start(t) + 0.5 * (4096 - 1) - t * 44100.0 / 96.0), 0.5) << "frame " << t;
}

TEST(Semitone, AToneLightsItsOwnSemitone) {
  const SemitoneOptions o;
  const SemitoneSpectrum s(o);
  for (int m : {45, 55, 60, 67, 72, 84, 96, 105}) {
    std::vector<float> x(22050);
    for (size_t i = 0; i < x.size(); ++i) x[i] = 0.3f * static_cast<float>(std::sin(2 * M_PI * midi_hz(m) * i / kRate));
    const std::vector<float> f = s.compute(x.data(), static_cast<int64_t>(x.size()));
    const float* row = f.data() + 24 * s.dim();
    int best = 0;
    for (int b = 1; b < o.num_bands(); ++b)
      if (row[b] > row[best]) best = b;
    EXPECT_EQ(o.lowest_midi + best, m);
  }
}

TEST(Semitone, AnOnsetRaisesTheFluxAndSilenceHasNone) {
  const SemitoneSpectrum s;
  std::vector<float> x(44100, 0.f);
  for (size_t i = 22050; i < x.size(); ++i) x[i] = 0.3f * static_cast<float>(std::sin(2 * M_PI * 440.0 * i / kRate));
  const std::vector<float> f = s.compute(x.data(), static_cast<int64_t>(x.size()));
  const int dim = s.dim(), flux = dim - 2;
  int peak = 0;
  for (int t = 0; t < 96; ++t)
    if (f[t * dim + flux] > f[peak * dim + flux]) peak = t;
  // The onset at frame 48 enters a frame's window 2048 samples (21 frames) before its centre.
  EXPECT_GE(peak, 48 - 22);
  EXPECT_LE(peak, 48 + 1);
  for (int t = 0; t < 20; ++t) EXPECT_EQ(f[t * dim + flux], 0.f) << "frame " << t;
  EXPECT_GT(f[peak * dim + flux], 0.5f);
}

TEST(Semitone, ThreadsGiveTheSameNumbers) {
  const std::vector<float> x = noisy_chord(3.0, 5);
  const SemitoneSpectrum s;
  EXPECT_EQ(s.compute(x.data(), int64_t(x.size()), 1), s.compute(x.data(), int64_t(x.size()), 3));
}

TEST(Semitone, BadInputIsRefused) {
  const SemitoneSpectrum s;
  std::vector<float> x(4095, 0.f);
  EXPECT_THROW(s.compute(x.data(), int64_t(x.size())), InvalidInput);
  SemitoneOptions o;
  o.fft_size = 3000;
  EXPECT_THROW(SemitoneSpectrum{o}, InvalidInput);
  o = {};
  o.highest_midi = 140;
  EXPECT_THROW(SemitoneSpectrum{o}, InvalidInput);
  EXPECT_THROW(features::named("chroma", "piano"), InvalidInput);
}

TEST(FeatureSet, ComputeRunsTheNamedSet) {
  const std::vector<float> x = noisy_chord(0.5, 7);
  const features::FeatureSpec mfcc = features::named("mfcc28", "piano"),
                              semi = features::named("semitone", "violin");
  EXPECT_EQ(features::compute(mfcc, x.data(), int64_t(x.size())), Mfcc().compute(x.data(), int64_t(x.size())));
  EXPECT_EQ(features::compute(semi, x.data(), int64_t(x.size())),
            SemitoneSpectrum(SemitoneOptions::for_instrument("violin")).compute(x.data(), int64_t(x.size())));
  EXPECT_EQ(features::from_json(semi.to_json(), "t").semitone.lowest_midi, 55);
  EXPECT_EQ(features::from_json(mfcc.to_json(), "t").name(), "mfcc28");
  EXPECT_THROW(features::from_json("{\"algorithm\": \"chroma\"}", "t"), InvalidInput);
  // The relative variant: the bands less the loudness, flux and loudness unchanged.
  const features::FeatureSpec rel = features::named("semitone-relative", "violin");
  EXPECT_EQ(features::from_json(rel.to_json(), "t").name(), "semitone-relative");
  const std::vector<float> a = features::compute(semi, x.data(), int64_t(x.size())),
                           r = features::compute(rel, x.data(), int64_t(x.size()));
  const int dim = semi.dim(), nb = dim - 2;
  for (size_t t = 0; t < a.size() / dim; ++t) {
    for (int b = 0; b < nb; ++b) ASSERT_NEAR(r[t * dim + b], a[t * dim + b] - a[t * dim + nb + 1], 1e-5);
    EXPECT_EQ(r[t * dim + nb], a[t * dim + nb]);
    EXPECT_EQ(r[t * dim + nb + 1], a[t * dim + nb + 1]);
  }
  std::string changed = semi.to_json();
  changed.replace(changed.find("\"fft_size\": 4096"), 16, "\"fft_size\": 1000");
  EXPECT_THROW(features::from_json(changed, "t"), InvalidInput);
}

// MFCC-28 and the semitone set side by side: each row is MFCC-28's row, then
// the semitone set's, exactly; the record names both and reads back; its last
// two columns are the onset strength and loudness the bow is planned from.
TEST(FeatureSet, BothSetsSideBySide) {
  const std::vector<float> x = noisy_chord(0.5, 7);
  const features::FeatureSpec both = features::named("mfcc28+semitone", "piano");
  const features::FeatureSpec semi = features::named("semitone", "piano");
  EXPECT_EQ(both.name(), "mfcc28+semitone");
  EXPECT_EQ(both.dim(), 28 + semi.dim());
  EXPECT_TRUE(both.ends_with_semitone());
  EXPECT_FALSE(features::named("mfcc28", "piano").ends_with_semitone());
  const std::vector<float> m = Mfcc().compute(x.data(), int64_t(x.size())),
                           s = features::compute(semi, x.data(), int64_t(x.size())),
                           b = features::compute(both, x.data(), int64_t(x.size()));
  const size_t frames = m.size() / 28, d = both.dim(), ds = semi.dim();
  ASSERT_EQ(b.size(), frames * d);
  for (size_t t = 0; t < frames; ++t) {
    for (size_t j = 0; j < 28; ++j) ASSERT_EQ(b[t * d + j], m[t * 28 + j]);
    for (size_t j = 0; j < ds; ++j) ASSERT_EQ(b[t * d + 28 + j], s[t * ds + j]);
  }
  // The same on two threads, each part split over them (a signal long enough that both split: the
  // semitone set's 576 analysed frames of 12 s, two threads from 512).
  const std::vector<float> y = noisy_chord(12.0, 8);
  const int64_t n = int64_t(y.size());
  const std::vector<float> m2 = Mfcc().compute(y.data(), n, 2), s2 = features::compute(semi, y.data(), n, 2),
                           b2 = features::compute(both, y.data(), n, 2);
  ASSERT_EQ(b2.size(), m2.size() / 28 * d);
  for (size_t t = 0; t < m2.size() / 28; ++t) {
    for (size_t j = 0; j < 28; ++j) ASSERT_EQ(b2[t * d + j], m2[t * 28 + j]);
    for (size_t j = 0; j < ds; ++j) ASSERT_EQ(b2[t * d + 28 + j], s2[t * ds + j]);
  }
  const features::FeatureSpec read = features::from_json(both.to_json(), "t");
  EXPECT_EQ(read.name(), "mfcc28+semitone");
  EXPECT_EQ(read.semitone.lowest_midi, semi.semitone.lowest_midi);
  EXPECT_EQ(read.to_json(), both.to_json());
  const std::string mfcc_twice = "{\"algorithm\": \"concatenation\", \"parts\": [" +
                                 features::named("mfcc28", "piano").to_json() + ", " +
                                 features::named("mfcc28", "piano").to_json() + "]}";
  EXPECT_THROW(features::from_json(mfcc_twice, "t"), InvalidInput);
  EXPECT_THROW(features::from_json("{\"algorithm\": \"concatenation\"}", "t"), InvalidInput);
}

// The piano's notes by hand (a pair's second network reads them): 88 keys in 44 bins per hand, onsets,
// bins sounding; the record reads back, names only the piano, and is never computed from the sound alone.
TEST(FeatureSet, NotesByHandAreThePianosAndNotComputedFromSound) {
  const features::FeatureSpec notes = features::named("notes-by-hand", "piano");
  EXPECT_EQ(notes.name(), "notes-by-hand");
  EXPECT_EQ(notes.dim(), 90);
  EXPECT_FALSE(notes.ends_with_semitone());
  EXPECT_EQ(features::from_json(notes.to_json(), "t").to_json(), notes.to_json());
  EXPECT_THROW(features::named("notes-by-hand", "violin"), InvalidInput);
  const std::vector<float> x = noisy_chord(0.5, 7);
  EXPECT_THROW(features::compute(notes, x.data(), int64_t(x.size())), InvalidInput);
  std::string changed = notes.to_json();
  changed.replace(changed.find("\"lowest_midi\":21"), 16, "\"lowest_midi\":22");
  EXPECT_THROW(features::from_json(changed, "t"), InvalidInput);
  EXPECT_NE(features::feature_names().find("notes-by-hand"), std::string::npos);
}

Model small_model(const features::FeatureSpec& spec) {
  Model m;
  const int I = spec.dim();
  m.features = spec;
  m.net = Network::random(I, 8, 3, 4);
  m.input_mean.assign(I, 0.5f), m.input_std.assign(I, 2.f);
  m.output_mean.assign(3, 1.f), m.output_std.assign(3, 20.f), m.shared_output_std = true;
  m.pca_mean.assign(100, 500.f), m.pca_components.assign(300, 0.1f);
  m.prepare();
  return m;
}

TEST(FeatureSet, ModelFilesRecordTheirSet) {
  const std::string path = ::testing::TempDir() + "semitone.safetensors";
  const Model m = small_model(features::named("semitone", "piano"));
  save_model(path, m);
  const Model n = load_model(path);
  EXPECT_EQ(n.features.name(), "semitone");
  EXPECT_EQ(n.net.input, 90);
  EXPECT_EQ(n.metadata.at("feature_set"), "semitone");
  std::vector<float> f(20 * 90);
  for (size_t i = 0; i < f.size(); ++i) f[i] = std::sin(0.1f * i);
  EXPECT_EQ(m.predict(f.data(), 20), n.predict(f.data(), 20));
  const Model old = small_model(features::FeatureSpec{});
  save_model(path, old);
  EXPECT_EQ(load_model(path).features.name(), "mfcc28");
  // Both sets side by side load back as what they are.
  save_model(path, small_model(features::named("mfcc28+semitone", "piano")));
  const Model both = load_model(path);
  EXPECT_EQ(both.features.name(), "mfcc28+semitone");
  EXPECT_EQ(both.net.input, 28 + 90);
}

TEST(FeatureSet, DatasetsRecordTheirSetAndCheckTheWidth) {
  const std::string folder = ::testing::TempDir() + "semitone-dataset";
  train::Dataset d;
  d.features = features::named("semitone", "violin");
  train::Sequence q;
  q.name = "a", q.steps = 5, q.features.assign(5 * 48, 1.f), q.keypoints.assign(5 * 100, 2.f);
  d.sequences.push_back(q);
  train::write_dataset(folder, d);
  const train::Dataset back = train::read_dataset(folder);
  EXPECT_EQ(back.features.name(), "semitone");
  EXPECT_EQ(back.sequences[0].features, q.features);
  // The same arrays without the record read as MFCC-28, and 48 columns are refused.
  std::ifstream in(folder + "/index.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j.erase("features");
  std::ofstream(folder + "/index.json") << j.dump();
  EXPECT_THROW(train::read_dataset(folder), InvalidInput);
  d.features = {};
  d.sequences[0].features.assign(5 * 28, 1.f);
  train::write_dataset(folder, d);
  EXPECT_EQ(train::read_dataset(folder).features.name(), "mfcc28");
}

}  // namespace
}  // namespace a2b
