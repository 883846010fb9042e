// Audio of a score: libfluidsynth at 44.1 kHz with a General MIDI soundfont,
// then the variation real recordings have (issue 4): room reverb (FluidSynth's
// own), a two-band EQ (RBJ shelving biquads at 250 Hz and 4 kHz), the room's
// own sound over the whole take (background noise at a chosen signal-to-noise
// ratio, coloured from white hiss to a low rumble by a one-pole low-pass, and
// mains hum), applause in the silences before the first note and after the
// last (an audience), and gain with a peak limit so nothing clips. The
// silences matter for training: there the performer is at rest, which teaches
// a model that sound without music means no motion (paper Fig. 7).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "synth/generator.h"
#include "synth/score.h"

namespace a2b::synth {

constexpr const char* kDefaultSoundfont = "/usr/share/sounds/sf2/FluidR3_GM.sf2";

struct RenderOptions {
  std::string soundfont = kDefaultSoundfont;
  int program = -1;            // General MIDI program; -1: 0 (acoustic grand) or 40 (violin)
  double sample_rate = 44100;  // Hz
  double tail_seconds = 1.5;   // rendered after the last note-off (release, reverb)
  bool reverb = true;
  double reverb_room = 0.3;    // FluidSynth room size 0..1
  double reverb_damp = 0.3;    // 0..1
  double reverb_level = 0.35;  // wet level 0..1
  double reverb_width = 0.8;   // 0..100
  double low_shelf_db = 0;     // EQ gain at and below 250 Hz
  double high_shelf_db = 0;    // EQ gain at and above 4 kHz
  double snr_db = 1000;        // music RMS over background-noise RMS; ≥ 200: no noise
  double noise_lowpass = 0.7;  // the noise's one-pole low-pass coefficient: 0 white hiss … 0.97 rumble
  double hum_db = -1000;       // mains hum (fundamental + 3 harmonics) re the music's RMS; ≤ −200: none
  double hum_hz = 50;          // the mains frequency, 50 or 60
  double applause_db = -1000;  // applause (RMS) re the music's RMS in the silences of ≥ 1 s before the
                               // first note (up to 0.3 s before it) and after the last (from 0.8 s after
                               // its end); ≤ −200: none
  // A steady noise (a fan, traffic, a hiss) re the music's RMS, in the same
  // silences as the applause, coloured by its own one-pole low-pass: the
  // performer waits at rest through it, which teaches a model that noise as
  // loud as music is no music (paper Fig. 7; the noise of `snr_db` is 20 dB
  // or more below the music); ≤ −200: none.
  double silence_noise_db = -1000;
  double silence_noise_lowpass = 0.5;  // its one-pole colour, as noise_lowpass (up to 0.9995) …
  bool silence_noise_pink = false;     // … or pink (−3 dB an octave) instead
  double gain_db = 0;          // output gain; the peak is then limited to 0.99
  uint64_t seed = 1;           // the noise, hum phases, applause and the silences' noise

  // A draw of the variation above (reverb, EQ ±6 dB, SNR 20–60 dB or none,
  // noise colour, hum at −50..−25 dB in a quarter of the takes, applause at
  // −12..+3 dB in half of them, steady noise in the silences at −6..+3 dB in
  // all (pink in half), gain −18..0 dB).
  static RenderOptions random(Rng& rng, const std::string& soundfont);
  std::string to_json() const;
};

// Mono samples (the mean of FluidSynth's stereo pair) at options.sample_rate.
// Throws InvalidInput naming the soundfont when it does not load or lacks the
// program.
std::vector<float> render_score(const Score& score, const RenderOptions& options);

// 16-bit PCM WAV, written atomically.
void write_wav(const std::string& path, const std::vector<float>& samples, double sample_rate);

}  // namespace a2b::synth
