#include "synth/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fluidsynth.h>
#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"

namespace a2b::synth {

RenderOptions RenderOptions::random(Rng& rng, const std::string& soundfont) {
  RenderOptions o;
  o.soundfont = soundfont;
  o.reverb = rng.chance(0.85);
  o.reverb_room = rng.uniform(0.1, 0.9);
  o.reverb_damp = rng.uniform(0.0, 0.7);
  o.reverb_level = rng.uniform(0.1, 0.7);
  o.reverb_width = rng.uniform(0.2, 1.0);
  o.low_shelf_db = rng.uniform(-6, 6);
  o.high_shelf_db = rng.uniform(-6, 6);
  o.snr_db = rng.chance(0.2) ? 1000 : rng.uniform(20, 60);
  o.gain_db = rng.uniform(-18, 0);
  o.seed = rng.next();
  o.noise_lowpass = rng.uniform(0, 0.95);
  o.hum_db = rng.chance(0.25) ? rng.uniform(-50, -25) : -1000;
  o.hum_hz = rng.chance(0.5) ? 50 : 60;
  o.applause_db = rng.chance(0.5) ? rng.uniform(-12, 3) : -1000;
  // Drawn from the take's own seed, so that the draws above, and what the
  // caller draws after this, are those of the takes before it was added.
  Rng silence(o.seed ^ 0x51e7ce);
  o.silence_noise_db = silence.uniform(-6, 3);
  // Its one-pole corner log-uniform over 5 Hz - 20 kHz: from a hiss to a rumble as deep as brown noise.
  o.silence_noise_lowpass = std::exp(-2 * M_PI * 5 * std::pow(4000.0, silence.uniform()) / o.sample_rate);
  o.silence_noise_pink = silence.chance(0.5);
  return o;
}

std::string RenderOptions::to_json() const {
  // The soundfont as a JSON string (quotes, backslashes and control bytes
  // escaped), and a buffer as long as the text: a long path was cut off.
  const std::string sf = nlohmann::json(soundfont).dump();
  auto print = [&](char* b, size_t n) {
    return std::snprintf(
        b, n,
        "{\"soundfont\": %s, \"program\": %d, \"sample_rate\": %g, \"reverb\": %s, \"reverb_room\": %.4f, "
        "\"reverb_damp\": %.4f, \"reverb_level\": %.4f, \"reverb_width\": %.4f, \"low_shelf_db\": %.3f, "
        "\"high_shelf_db\": %.3f, \"snr_db\": %.3f, \"noise_lowpass\": %.4f, \"hum_db\": %.3f, \"hum_hz\": %g, "
        "\"applause_db\": %.3f, \"silence_noise_db\": %.3f, \"silence_noise_lowpass\": %.6f, "
        "\"silence_noise_pink\": %s, \"gain_db\": %.3f, \"seed\": %llu}",
        sf.c_str(), program, sample_rate, reverb ? "true" : "false", reverb_room, reverb_damp, reverb_level,
        reverb_width, low_shelf_db, high_shelf_db, snr_db, noise_lowpass, hum_db, hum_hz, applause_db,
        silence_noise_db, silence_noise_lowpass, silence_noise_pink ? "true" : "false", gain_db,
        static_cast<unsigned long long>(seed));
  };
  std::string out(static_cast<size_t>(print(nullptr, 0)), '\0');
  print(out.data(), out.size() + 1);
  return out;
}

namespace {

struct SynthDeleter {
  void operator()(fluid_synth_t* s) const { delete_fluid_synth(s); }
};
struct SettingsDeleter {
  void operator()(fluid_settings_t* s) const { delete_fluid_settings(s); }
};

// RBJ audio-EQ-cookbook shelf, S = 1.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0, z1 = 0, z2 = 0;
  static Biquad shelf(bool high, double f0, double db, double fs) {
    const double A = std::pow(10.0, db / 40), w = 2 * M_PI * f0 / fs, c = std::cos(w), s = std::sin(w);
    const double alpha = s / 2 * std::sqrt(2.0), sq = 2 * std::sqrt(A) * alpha;
    Biquad q;
    double a0;
    if (!high) {
      q.b0 = A * ((A + 1) - (A - 1) * c + sq);
      q.b1 = 2 * A * ((A - 1) - (A + 1) * c);
      q.b2 = A * ((A + 1) - (A - 1) * c - sq);
      a0 = (A + 1) + (A - 1) * c + sq;
      q.a1 = -2 * ((A - 1) + (A + 1) * c);
      q.a2 = (A + 1) + (A - 1) * c - sq;
    } else {
      q.b0 = A * ((A + 1) + (A - 1) * c + sq);
      q.b1 = -2 * A * ((A - 1) + (A + 1) * c);
      q.b2 = A * ((A + 1) + (A - 1) * c - sq);
      a0 = (A + 1) - (A - 1) * c + sq;
      q.a1 = 2 * ((A - 1) - (A + 1) * c);
      q.a2 = (A + 1) - (A - 1) * c - sq;
    }
    q.b0 /= a0, q.b1 /= a0, q.b2 /= a0, q.a1 /= a0, q.a2 /= a0;
    return q;
  }
  void run(std::vector<float>& x) {
    for (float& v : x) {
      const double y = b0 * v + z1;
      z1 = b1 * v - a1 * y + z2;
      z2 = b2 * v - a2 * y;
      v = static_cast<float>(y);
    }
  }
};

double mean_square(const std::vector<float>& x, int64_t a, int64_t b) {
  double sq = 0;
  for (int64_t i = a; i < b; ++i) sq += double(x[i]) * x[i];
  return b > a ? sq / double(b - a) : 0;
}

// Adds y to x from sample a on, scaled to `rms` and faded in and out over 0.3 s.
void add_faded(std::vector<float>& x, int64_t a, const std::vector<float>& y, double rms, double fs) {
  const int64_t n = static_cast<int64_t>(y.size());
  const double scale = rms / std::sqrt(std::max(mean_square(y, 0, n), 1e-30)), fade = 0.3 * fs;
  for (int64_t i = 0; i < n; ++i)
    x[a + i] += static_cast<float>(scale * y[i] * std::min({1.0, i / fade, (n - i) / fade}));
}

// Applause over [a, b): Poisson claps (bursts of low-passed noise decaying in
// 3–9 ms, of random strength) at `rate` per second, faded in and out over
// 0.3 s, scaled to `rms`.
void add_applause(std::vector<float>& x, int64_t a, int64_t b, double rms, double rate, double fs, Rng& rng) {
  std::vector<float> y(b - a, 0.f);
  const int64_t n = static_cast<int64_t>(y.size());
  for (double t = -std::log(1 - rng.uniform()) / rate; t * fs < n; t += -std::log(1 - rng.uniform()) / rate) {
    const double tau = rng.uniform(0.003, 0.009) * fs, amp = rng.uniform(0.3, 1), lp = rng.uniform(0.2, 0.7);
    double z = 0;
    for (int64_t i = static_cast<int64_t>(t * fs), k = 0; i < n && k < 6 * tau; ++i, ++k) {
      z = lp * z + (1 - lp) * rng.normal();
      y[i] += static_cast<float>(amp * std::exp(-k / tau) * z);
    }
  }
  add_faded(x, a, y, rms, fs);
}

// A steady noise over [a, b), one-pole low-passed or pink (Paul Kellet's
// economy three-pole approximation of −3 dB an octave: within 0.6 dB per
// octave over 50 Hz – 12.8 kHz, measured), faded in and out over 0.3 s,
// scaled to `rms`.
void add_steady_noise(std::vector<float>& x, int64_t a, int64_t b, double rms, double lowpass, bool pink, double fs,
                      Rng& rng) {
  std::vector<float> y(b - a);
  double z = 0, p0 = 0, p1 = 0, p2 = 0;
  for (float& v : y) {
    const double white = rng.normal();
    if (pink) {
      p0 = 0.99765 * p0 + 0.0990460 * white;
      p1 = 0.96300 * p1 + 0.2965164 * white;
      p2 = 0.57000 * p2 + 1.0526913 * white;
      v = static_cast<float>(p0 + p1 + p2 + 0.1848 * white);
    } else {
      v = static_cast<float>(z = lowpass * z + (1 - lowpass) * white);
    }
  }
  add_faded(x, a, y, rms, fs);
}

// The room's sound (RenderOptions: noise, hum, applause), levels relative to
// the RMS of the music between the first onset and the last note's end.
void add_room(std::vector<float>& x, const Score& score, const RenderOptions& o) {
  const int64_t total = static_cast<int64_t>(x.size()), fs = static_cast<int64_t>(o.sample_rate);
  const int64_t m0 = std::clamp<int64_t>(std::llround(score.first_onset() * fs), 0, total);
  const int64_t m1 = std::clamp<int64_t>(std::llround(score.duration() * fs), m0, total);
  const double music_rms = std::sqrt(mean_square(x, m0, m1));
  Rng rng(o.seed);
  if (o.snr_db < 200) {
    // One-pole low-pass y += (1 − a)(white − y); its RMS is sqrt((1 − a)/(1 + a)) of the white noise's.
    const double a = std::clamp(o.noise_lowpass, 0.0, 0.99);
    const double scale = music_rms * std::pow(10.0, -o.snr_db / 20) / std::sqrt((1 - a) / (1 + a));
    double y = 0;
    for (float& v : x) {
      y = a * y + (1 - a) * rng.normal();
      v += static_cast<float>(scale * y);
    }
  }
  if (o.hum_db > -200) {
    const double amp[4] = {1, 0.5, 0.3, 0.2}, norm = std::sqrt((1 + 0.25 + 0.09 + 0.04) / 2);
    double phase[4];
    for (double& p : phase) p = rng.uniform(0, 2 * M_PI);
    const double g = music_rms * std::pow(10.0, o.hum_db / 20) / norm;
    for (int64_t i = 0; i < total; ++i)
      for (int h = 0; h < 4; ++h)
        x[i] += static_cast<float>(g * amp[h] * std::sin(2 * M_PI * (h + 1) * o.hum_hz * i / o.sample_rate + phase[h]));
  }
  const int64_t before = m0 - static_cast<int64_t>(0.3 * fs), after = m1 + static_cast<int64_t>(0.8 * fs);
  if (o.applause_db > -200) {
    const double rms = music_rms * std::pow(10.0, o.applause_db / 20), rate = rng.uniform(30, 150);
    if (before >= fs) add_applause(x, 0, before, rms, rate, o.sample_rate, rng);
    if (total - after >= fs) add_applause(x, after, total, rms, rate, o.sample_rate, rng);
  }
  if (o.silence_noise_db > -200) {
    const double rms = music_rms * std::pow(10.0, o.silence_noise_db / 20);
    const double a = std::clamp(o.silence_noise_lowpass, 0.0, 0.9995);
    const bool pink = o.silence_noise_pink;
    if (before >= fs) add_steady_noise(x, 0, before, rms, a, pink, o.sample_rate, rng);
    if (total - after >= fs) add_steady_noise(x, after, total, rms, a, pink, o.sample_rate, rng);
  }
}

struct Event {
  double time;
  int order;  // note-offs, then controllers, then note-ons at one time
  int kind;   // 0 off, 1 control, 2 on
  int a, b;
};

}  // namespace

std::vector<float> render_score(const Score& score, const RenderOptions& o) {
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(o.soundfont)) throw InvalidInput(o.soundfont + ": the soundfont file does not exist");
  fluid_set_log_function(FLUID_PANIC, nullptr, nullptr);
  fluid_set_log_function(FLUID_ERR, nullptr, nullptr);
  fluid_set_log_function(FLUID_WARN, nullptr, nullptr);
  fluid_set_log_function(FLUID_INFO, nullptr, nullptr);
  fluid_set_log_function(FLUID_DBG, nullptr, nullptr);
  std::unique_ptr<fluid_settings_t, SettingsDeleter> settings(new_fluid_settings());
  if (!settings) throw Error("FluidSynth: cannot create its settings");
  fluid_settings_setnum(settings.get(), "synth.sample-rate", o.sample_rate);
  fluid_settings_setint(settings.get(), "synth.reverb.active", o.reverb ? 1 : 0);
  fluid_settings_setint(settings.get(), "synth.chorus.active", 0);
  fluid_settings_setnum(settings.get(), "synth.gain", 0.4);
  fluid_settings_setint(settings.get(), "synth.polyphony", 256);
  fluid_settings_setint(settings.get(), "synth.cpu-cores", 1);
  std::unique_ptr<fluid_synth_t, SynthDeleter> synth(new_fluid_synth(settings.get()));
  if (!synth) throw Error("FluidSynth: cannot create a synthesizer");
  const int sfid = fluid_synth_sfload(synth.get(), o.soundfont.c_str(), 1);
  if (sfid == FLUID_FAILED) throw InvalidInput(o.soundfont + ": FluidSynth cannot load this soundfont");
  const int program = o.program >= 0 ? o.program : score.instrument == Instrument::piano ? 0 : 40;
  for (int ch = 0; ch < 2; ++ch)
    if (fluid_synth_program_select(synth.get(), ch, sfid, 0, program) == FLUID_FAILED)
      throw InvalidInput(o.soundfont + ": the soundfont has no program " + std::to_string(program) + " in bank 0");
  if (o.reverb) {
    fluid_synth_set_reverb_group_roomsize(synth.get(), -1, o.reverb_room);
    fluid_synth_set_reverb_group_damp(synth.get(), -1, o.reverb_damp);
    fluid_synth_set_reverb_group_width(synth.get(), -1, o.reverb_width);
    fluid_synth_set_reverb_group_level(synth.get(), -1, o.reverb_level);
  }

  // Events, with each hand on its own channel (controllers go to both).
  std::vector<Event> ev;
  const bool violin = score.instrument == Instrument::violin;
  for (const Note& n : score.notes) {
    const int ch = violin ? 0 : n.hand;
    if (violin) ev.push_back({n.start, 1, 1, (ch << 8) | 1, static_cast<int>(std::lround(n.vibrato * 127))});
    ev.push_back({n.start, 2, 2, (ch << 8) | n.pitch, n.velocity});
    ev.push_back({n.end, 0, 0, (ch << 8) | n.pitch, 0});
  }
  for (const Control& c : score.controls)
    for (int ch = 0; ch < (violin ? 1 : 2); ++ch) ev.push_back({c.time, 1, 1, (ch << 8) | c.controller, c.value});
  std::stable_sort(ev.begin(), ev.end(), [](const Event& x, const Event& y) {
    return x.time != y.time ? x.time < y.time : x.order < y.order;
  });

  const int64_t total = static_cast<int64_t>(std::ceil((score.duration() + o.tail_seconds) * o.sample_rate));
  std::vector<float> left(total), right(total);
  int64_t done = 0;
  auto render_to = [&](int64_t until) {
    until = std::min(until, total);
    while (done < until) {
      const int n = static_cast<int>(std::min<int64_t>(4096, until - done));
      fluid_synth_write_float(synth.get(), n, left.data() + done, 0, 1, right.data() + done, 0, 1);
      done += n;
    }
  };
  for (const Event& e : ev) {
    render_to(static_cast<int64_t>(std::llround(e.time * o.sample_rate)));
    const int ch = e.a >> 8, k = e.a & 0xFF;
    if (e.kind == 2) fluid_synth_noteon(synth.get(), ch, k, e.b);
    else if (e.kind == 0) fluid_synth_noteoff(synth.get(), ch, k);
    else fluid_synth_cc(synth.get(), ch, k, e.b);
  }
  render_to(total);

  std::vector<float> mono(total);
  for (int64_t i = 0; i < total; ++i) mono[i] = 0.5f * (left[i] + right[i]);
  if (std::abs(o.low_shelf_db) > 1e-6) Biquad::shelf(false, 250, o.low_shelf_db, o.sample_rate).run(mono);
  if (std::abs(o.high_shelf_db) > 1e-6) Biquad::shelf(true, 4000, o.high_shelf_db, o.sample_rate).run(mono);
  add_room(mono, score, o);
  double g = std::pow(10.0, o.gain_db / 20), peak = 0;
  for (float v : mono) peak = std::max(peak, double(std::abs(v)));
  if (peak * g > 0.99) g = 0.99 / peak;
  for (float& v : mono) v = static_cast<float>(v * g);
  return mono;
}

void write_wav(const std::string& path, const std::vector<float>& samples, double sample_rate) {
  const uint32_t rate = static_cast<uint32_t>(std::lround(sample_rate));
  const uint32_t bytes = static_cast<uint32_t>(samples.size() * 2);
  std::string h = "RIFF";
  auto u32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) h += char((v >> (8 * i)) & 0xFF); };
  auto u16 = [&](uint16_t v) { h += char(v & 0xFF), h += char(v >> 8); };
  u32(36 + bytes), h += "WAVEfmt ", u32(16), u16(1), u16(1), u32(rate), u32(rate * 2), u16(2), u16(16);
  h += "data", u32(bytes);
  std::string data(bytes, '\0');
  for (size_t i = 0; i < samples.size(); ++i) {
    const float v = std::clamp(samples[i], -1.f, 1.f);
    const int16_t s = static_cast<int16_t>(std::lround(v * 32767));
    data[2 * i] = char(s & 0xFF), data[2 * i + 1] = char((s >> 8) & 0xFF);
  }
  AtomicFile f(path);
  f.write(h);
  f.write(data);
  f.commit();
}

}  // namespace a2b::synth
