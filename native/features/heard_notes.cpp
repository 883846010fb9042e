#include "features/heard_notes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/fast_exp.h"

namespace a2b::features {

namespace {

constexpr float kEps = 1e-9f;
constexpr float kFloor = 1e-3f;  // of the step's mean magnitude, added before its updates
constexpr int kHeardVelocity = 76;  // what a heard note is given (a mezzo-forte in the scores trained on)

// 16 floats: one zmm register with AVX-512, two ymm with AVX2 (as in model/kernels.cpp; -Wpsabi
// warns that such a vector would pass differently with and without AVX-512: none is passed here).
#pragma GCC diagnostic ignored "-Wpsabi"
typedef float v16 __attribute__((vector_size(64)));
constexpr int kBlocks = 6;              // the vectors of a padded row
constexpr int kPadded = 16 * kBlocks;   // 96: the piano's 88 bands and 92 components fit

// W and Wᵀ with their rows padded to 96 floats with zeros, so that each product of an update
// keeps its 96 sums in six vector registers while it walks the rows.
struct Padded {
  int bands, components;
  std::vector<float> w;       // [bands × 96]: row m is band m over the components
  std::vector<float> wt;      // [components × 96]: row c is component c over the bands
  std::vector<float> colsum;  // [96]: Σ_m W[m][c] + ε (1 in the padding)
  explicit Padded(const KeyTemplates& t)
      : bands(t.bands), components(t.components), w(size_t(bands) * kPadded, 0.0f),
        wt(size_t(components) * kPadded, 0.0f), colsum(kPadded, 1.0f) {
    if (bands > kPadded || components > kPadded) throw Error("key templates beyond 96 bands or components");
    for (int c = 0; c < components; ++c) colsum[c] = kEps;
    for (int m = 0; m < bands; ++m)
      for (int c = 0; c < components; ++c) {
        const float x = t.w[size_t(m) * components + c];
        w[size_t(m) * kPadded + c] = wt[size_t(c) * kPadded + m] = x;
        colsum[c] += x;
      }
  }
};

// sum = Σ_i scale[i] · row i of `rows` (count rows of 96 floats), in two sets of six vectors, even
// rows and odd rows: a multiply-add waits only for the one before it in its own set, so two chains
// of half the length keep both FMA units busy. Inlined into each clone of update() (its vectors
// go by reference: see model/kernels.cpp, A2B_V16_HELPER).
inline __attribute__((always_inline)) void sum_of_scaled_rows(const float* __restrict rows,
                                                              const float* __restrict scale, int count,
                                                              v16 (&sum)[kBlocks]) {
  v16 odd[kBlocks] = {};
  for (int j = 0; j < kBlocks; ++j) sum[j] = v16{};
  int i = 0;
  for (; i + 1 < count; i += 2) {
    const float* row = rows + size_t(i) * kPadded;
    for (int j = 0; j < kBlocks; ++j) {
      v16 x, x_odd;
      std::memcpy(&x, row + 16 * j, sizeof x);
      std::memcpy(&x_odd, row + kPadded + 16 * j, sizeof x_odd);
      sum[j] += x * scale[i];
      odd[j] += x_odd * scale[i + 1];
    }
  }
  for (; i < count; ++i)
    for (int j = 0; j < kBlocks; ++j) {
      v16 x;
      std::memcpy(&x, rows + size_t(i) * kPadded + 16 * j, sizeof x);
      sum[j] += x * scale[i];
    }
  for (int j = 0; j < kBlocks; ++j) sum[j] += odd[j];
}

// `iterations` updates h ← h ⊙ Wᵀ(v / Wh) / Wᵀ1 of one step; v and h [96], zero in the padding.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void update(
    const Padded& p, const float* __restrict v, int iterations, float* __restrict h) {
  alignas(64) float ratio[kPadded];
  v16 vv[kBlocks], colsum[kBlocks], y[kBlocks], acc[kBlocks];
  for (int j = 0; j < kBlocks; ++j) {
    std::memcpy(&vv[j], v + 16 * j, sizeof(v16));
    std::memcpy(&colsum[j], p.colsum.data() + 16 * j, sizeof(v16));
  }
  for (int i = 0; i < iterations; ++i) {
    sum_of_scaled_rows(p.wt.data(), h, p.components, y);  // Wh, as Σ_c h[c] · (column c of W)
    for (int j = 0; j < kBlocks; ++j) {
      const v16 r = vv[j] / (y[j] + kEps);  // v / Wh; 0 in the padding, where v is 0
      std::memcpy(ratio + 16 * j, &r, sizeof r);
    }
    sum_of_scaled_rows(p.w.data(), ratio, p.bands, acc);  // Wᵀ(v / Wh)
    for (int j = 0; j < kBlocks; ++j) {
      v16 x;
      std::memcpy(&x, h + 16 * j, sizeof x);
      x *= acc[j] / colsum[j];
      std::memcpy(h + 16 * j, &x, sizeof x);
    }
  }
}

// v[m] = √(e^max(S[m], 0) − 1): the band magnitudes under the semitone set's S = ln(1 + power).
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void magnitudes(
    const float* __restrict s, int n, float* __restrict v) {
#pragma omp simd
  for (int m = 0; m < n; ++m) v[m] = std::sqrt(std::max(exp_approx(std::max(s[m], 0.0f)) - 1.0f, 0.0f));
}

}  // namespace

void HearingOptions::check() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw InvalidInput(std::string("hearing: ") + what);
  };
  need(absolute >= 0 && std::isfinite(absolute), "absolute must be a finite number >= 0");
  need(relative >= 0 && relative <= 1, "relative must lie in [0, 1]");
  need(max_noise_share > 0 && max_noise_share <= 1, "max_noise_share must lie in (0, 1]");
  need(noise_steps >= 0 && noise_steps <= 960, "noise_steps must lie in 0..960");
  need(first_iterations >= 1 && first_iterations <= 10000, "first_iterations must lie in 1..10000");
  need(iterations >= 1 && iterations <= 10000, "iterations must lie in 1..10000");
  need(analysis_every >= 1 && analysis_every <= 8, "analysis_every must lie in 1..8");
  need(min_steps >= 1, "min_steps must be at least 1");
  for (size_t i = 0; i < ignored_keys.size(); ++i)
    need(ignored_keys[i] >= 0 && ignored_keys[i] <= 127 && (i == 0 || ignored_keys[i] > ignored_keys[i - 1]),
         "ignored_keys must be MIDI numbers 0..127 in increasing order");
  need(context_seconds > 0 && std::isfinite(context_seconds), "context_seconds must be positive");
  need(tail >= 0 && tail < 0.5, "tail must lie in [0, 0.5)");
  need(min_span >= 0, "min_span must be at least 0");
  need(step_rate > 0 && std::isfinite(step_rate), "step_rate must be positive");
}

std::string HearingOptions::to_json() const {
  nlohmann::json j;
  j["algorithm"] = "kl-nmf, warm-started";
  j["absolute"] = absolute;
  j["relative"] = relative;
  j["max_noise_share"] = max_noise_share;
  j["noise_steps"] = noise_steps;
  j["first_iterations"] = first_iterations;
  j["iterations"] = iterations;
  j["analysis_every"] = analysis_every;
  j["min_steps"] = min_steps;
  if (!ignored_keys.empty()) j["ignored_keys"] = ignored_keys;
  j["held_by"] = "3 of 5 steps";
  j["hands"] = "in context";
  j["context_seconds"] = context_seconds;
  j["tail"] = tail;
  j["min_span"] = min_span;
  j["step_rate"] = step_rate;
  j["velocity"] = kHeardVelocity;
  return j.dump();
}

HearingOptions HearingOptions::from_json(const std::string& text, const std::string& where) {
  HearingOptions o;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    o.absolute = j.at("absolute").get<double>();
    o.relative = j.at("relative").get<double>();
    o.max_noise_share = j.at("max_noise_share").get<double>();
    o.noise_steps = j.at("noise_steps").get<int>();
    o.first_iterations = j.at("first_iterations").get<int>();
    o.iterations = j.at("iterations").get<int>();
    o.analysis_every = j.at("analysis_every").get<int>();
    o.min_steps = j.at("min_steps").get<int>();
    o.ignored_keys = j.contains("ignored_keys") ? j.at("ignored_keys").get<std::vector<int>>() : std::vector<int>{};
    o.context_seconds = j.at("context_seconds").get<double>();
    o.tail = j.at("tail").get<double>();
    o.min_span = j.at("min_span").get<int>();
    o.step_rate = j.at("step_rate").get<double>();
    o.check();
    if (j != nlohmann::json::parse(o.to_json())) throw InvalidInput("a variant this a2b does not hear with");
  } catch (const nlohmann::json::exception&) {
    throw InvalidInput(where + ": the hearing record is not JSON with every option of features/heard_notes.h");
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ": " + e.what());
  }
  return o;
}

void KeyTemplates::check(const std::string& where) const {
  if (bands < 1 || components < bands || components > kPadded || int64_t(w.size()) != int64_t(bands) * components)
    throw InvalidInput(where + ": the key templates must be [bands x components] with bands <= components <= 96");
  for (float x : w)
    if (!std::isfinite(x) || x < 0) throw InvalidInput(where + ": the key templates must be finite and >= 0");
  for (int c = 0; c < components; ++c) {
    float s = 0;
    for (int m = 0; m < bands; ++m) s += w[int64_t(m) * components + c];
    if (!(s > 0)) throw InvalidInput(where + ": key template " + std::to_string(c) + " is all zero");
  }
}

std::vector<float> key_activations(const float* semitone, int64_t T, int stride, const KeyTemplates& templates,
                                   const HearingOptions& options) {
  const Padded p(templates);
  const int B = p.bands, C = p.components, every = options.analysis_every;
  if (stride < B) throw Error("key_activations: rows narrower than the templates' bands");
  std::vector<float> out(size_t(T) * C), v(kPadded, 0.0f), h(kPadded, 0.0f);
  for (int64_t t = 0; t < T; t += every) {
    magnitudes(semitone + t * stride, B, v.data());
    double sum = 0;
    for (int m = 0; m < B; ++m) sum += v[m];
    const float mean = float(sum / B);
    for (int c = 0; c < C; ++c) h[c] = t == 0 ? mean + kEps : h[c] + (kFloor * mean + kEps);
    update(p, v.data(), t == 0 ? options.first_iterations : options.iterations, h.data());
    std::copy_n(h.begin(), C, out.begin() + t * C);
  }
  // The steps between: linear between the analysed ones around them; after the last, held.
  for (int64_t t = 0; t < T; ++t) {
    const int64_t a = t / every * every, b = a + every;
    if (t == a) continue;
    float* row = out.data() + t * C;
    const float* before = out.data() + a * C;
    if (b >= T) {
      std::copy_n(before, C, row);
      continue;
    }
    const float* after = out.data() + b * C;
    const float w = float(t - a) / float(every);
    for (int c = 0; c < C; ++c) row[c] = before[c] + w * (after[c] - before[c]);
  }
  return out;
}

std::vector<HeardNote> notes_from_activations(const std::vector<float>& activations, int64_t T,
                                              const KeyTemplates& templates, int lowest_midi,
                                              const HearingOptions& options) {
  const int keys = templates.bands, components = templates.components;
  std::vector<double> colsum(components, 0.0);  // (Wᵀ1)_c: what a unit of component c adds to the step's magnitude
  for (int m = 0; m < keys; ++m)
    for (int c = 0; c < components; ++c) colsum[c] += templates.w[size_t(m) * components + c];
  std::vector<double> share(size_t(T) + 1, 0.0);  // cumulative sums of each step's noise share n_s
  for (int64_t t = 0; t < T; ++t) {
    const float* h = activations.data() + t * components;
    double all = 0, noise = 0;
    for (int c = 0; c < components; ++c) (c < keys ? all : noise) += colsum[c] * h[c];
    all += noise;
    share[t + 1] = share[t] + (all > 0 ? noise / all : 0.0);
  }
  // heard[t][k]; then held: heard in 3 of the 5 steps t − 2 .. t + 2 (steps beyond either end count as
  // unheard), step by step over all keys at once; each key's runs of held steps are its notes.
  std::vector<uint8_t> heard(size_t(T) * keys, 0);
  for (int64_t t = 0; t < T; ++t) {
    const int64_t a = std::max<int64_t>(0, t - options.noise_steps), b = std::min(T, t + options.noise_steps + 1);
    if (share[b] - share[a] > options.max_noise_share * double(b - a)) continue;  // a noise, not notes
    const float* h = activations.data() + t * components;
    const float loudest = *std::max_element(h, h + keys);
    for (int k = 0; k < keys; ++k)
      heard[t * keys + k] = h[k] > options.absolute && h[k] > options.relative * loudest;
  }
  std::vector<HeardNote> notes;
  std::vector<int64_t> run(keys, -1);  // the first step of each key's current run of held steps
  std::vector<int> votes(keys, 0);  // heard in t − 2 .. t + 2, kept as the window slides
  for (int64_t t = 0; t <= T; ++t) {
    if (t == 0)
      for (int64_t s = 0; s <= std::min<int64_t>(T - 1, 2); ++s)
        for (int k = 0; k < keys; ++k) votes[k] += heard[s * keys + k];
    else if (t < T) {
      if (t + 2 < T)
        for (int k = 0; k < keys; ++k) votes[k] += heard[(t + 2) * keys + k];
      if (t - 3 >= 0)
        for (int k = 0; k < keys; ++k) votes[k] -= heard[(t - 3) * keys + k];
    }
    for (int k = 0; k < keys; ++k) {
      const bool now = t < T && votes[k] >= 3;
      if (now && run[k] < 0) run[k] = t;
      if (!now && run[k] >= 0) {
        const bool ignored = std::binary_search(options.ignored_keys.begin(), options.ignored_keys.end(), lowest_midi + k);
        if (t - run[k] >= options.min_steps && !ignored) notes.push_back({run[k], t, lowest_midi + k, 0});
        run[k] = -1;
      }
    }
  }
  std::sort(notes.begin(), notes.end(), [](const HeardNote& a, const HeardNote& b) {
    return a.start != b.start ? a.start < b.start : a.pitch < b.pitch;
  });
  return notes;
}

void hands_in_context(std::vector<HeardNote>& notes, const HearingOptions& options) {
  const double context = options.context_seconds * options.step_rate;  // in steps
  int64_t longest = 0;
  for (const HeardNote& n : notes) longest = std::max(longest, n.end - n.start);
  std::vector<int> hands(notes.size());
  std::vector<std::pair<int, double>> around;  // (pitch, weight) of the notes sounding near one note's onset
  for (size_t i = 0; i < notes.size(); ++i) {
    const double onset = double(notes[i].start), from = onset - context, to = onset + context;
    around.clear();
    // notes are sorted by start: those that may overlap [from, to) start after from − longest
    size_t j = std::lower_bound(notes.begin(), notes.end(), int64_t(std::floor(from)) - longest,
                                [](const HeardNote& n, int64_t s) { return n.start < s; }) -
               notes.begin();
    for (; j < notes.size() && double(notes[j].start) < to; ++j) {
      double w = std::min(double(notes[j].end), to) - std::max(double(notes[j].start), from);
      if (j == i) w = std::max(w, 1e-3 * options.step_rate);  // the note itself always counts
      if (w > 0) around.push_back({notes[j].pitch, w});
    }
    std::sort(around.begin(), around.end());
    double total = 0;
    for (const auto& a : around) total += a.second;
    // the pitch at the first weighted cumulative share ≥ q
    auto quantile = [&](double q) {
      double cumulative = 0;
      for (const auto& a : around) {
        cumulative += a.second;
        if (cumulative / total >= q) return a.first;
      }
      return around.back().first;
    };
    const int lo = quantile(options.tail), hi = quantile(1.0 - options.tail);
    const double split = hi - lo >= options.min_span ? (lo + hi) / 2.0 : 60.0;
    hands[i] = notes[i].pitch >= split ? 0 : 1;
  }
  for (size_t i = 0; i < notes.size(); ++i) notes[i].hand = hands[i];
}

std::vector<float> notes_by_hand(const std::vector<HeardNote>& notes, int64_t T, int keys, int lowest_midi) {
  const int width = keys + 2;
  std::vector<float> roll(size_t(T) * width, 0.0f);
  const float level = kHeardVelocity / 127.0f;
  for (const HeardNote& n : notes) {
    const int key = n.pitch - lowest_midi;
    if (key < 0 || key >= keys) continue;
    const int bin = n.hand * (keys / 2) + key / 2;
    for (int64_t t = std::max<int64_t>(n.start, 0); t < std::min(n.end, T); ++t) roll[t * width + bin] = level;
    if (n.start >= 0 && n.start < T) roll[n.start * width + keys] += 1;
  }
  for (int64_t t = 0; t < T; ++t) {
    const float* row = roll.data() + t * width;
    roll[t * width + keys + 1] = float(std::count_if(row, row + keys, [](float x) { return x > 0; }));
  }
  return roll;
}

}  // namespace a2b::features
