// The notes a piano recording plays, heard from its semitone set, and the
// hand that plays each (models/README.md, sessions 17 and 18): a pianist's
// wrists follow where each hand's notes are, which the sound's spectrum
// shows only after a transcription.
//
//   v_t[m] = √(exp S[t][m] − 1), S the semitone set's 88 bands (semitone.h): each band's magnitude;
//   v_t ≈ W h_t, W ≥ 0 [88 bands × C] one template per key (then C − 88 noise components),
//   learnt from training takes by scripts/nmf_probe.py learn; h_t ≥ 0 its activations,
//   fitted with W fixed by the multiplicative updates that lower the generalised
//   Kullback–Leibler divergence D(v ‖ Wh) (Lee & Seung 2001):
//     h ← h ⊙ Wᵀ(v / Wh) / Wᵀ1,
//   `first_iterations` of them at step 0 from h = mean(v_0), `iterations` at each later
//   analysed step t (every analysis_every-th) from h_{t−e} + 0.001 · mean(v_t) (a warm start:
//   the spectrum changes little in a step or two, and the floor lets a key silent until now
//   come in); the steps between analysed ones interpolated linearly, those after the last held;
//   key k is heard at step t when h_t[k] > absolute and h_t[k] > relative · max_j h_t[j],
//   unless the noise components make more than max_noise_share of the modelled magnitude
//   around the step: the mean over the steps t − noise_steps .. t + noise_steps of
//   n_s = Σ_{c ≥ 88} (Wᵀ1)_c h_s[c] / Σ_c (Wᵀ1)_c h_s[c] (white or brown noise as loud as music
//   would otherwise be heard as notes, dozens a second in white noise);
//   held where heard in 3 of the 5 steps t − 2 .. t + 2; a run of min_steps or more is a note,
//   unless its key is one of ignored_keys.
//
// Hands (hands_in_context): for each note, the notes sounding within ±context
// seconds of its onset, weighted by how long they sound there, split at the
// midpoint of their weighted tail and 1 − tail pitch quantiles (so a stray note
// at either end moves neither); a span under min_span semitones (one hand's
// reach) splits at middle C. A note at or above the split is the right hand's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::features {

struct HeardNote {
  int64_t start = 0, end = 0;  // 96 Hz steps, [start, end)
  int pitch = 60;              // MIDI note number
  int hand = 0;                // 0 right, 1 left
};

struct HearingOptions {
  double absolute = 256, relative = 0.4;  // chosen on training takes (session 17)
  // Chosen on training takes (session 18): 0.14 % of the steps where their scores sound are
  // silenced, and no note is heard in their leads (the room's steady noise, as loud as the music).
  double max_noise_share = 0.2;
  int noise_steps = 12;
  // 7 updates a step (session 18): the fewest that keep key-steps of 40 training sequences at F1
  // 0.693 (0.701 with 10 at every step) and the bake at 500x (bench/bake_bench.cpp pair: 514x).
  int first_iterations = 80, iterations = 7;
  // Every analysis_every-th step is analysed (the warm start from the analysed step before), the
  // steps between interpolated linearly: the semitone set itself analyses every second frame and
  // interpolates the ones between (semitone.h), so they add little to hear. 2 (session 18): the
  // bake's 500x needs it, with the iterations above.
  int analysis_every = 2;
  int min_steps = 4;
  // Keys (MIDI) never heard: those whose heard notes on 40 training sequences are under a quarter
  // true, among keys heard there 5 times or more (session 19, the shipped key templates): A0–C#1,
  // D#1, E1, F#1 at the bottom (1 of 87 true for A0), G7, B7 and C8 at the top. They are what the
  // room's rumble and the partials' leak become; real music is seldom there. Sorted. A record
  // without the field (a pair of session 18) hears every key.
  std::vector<int> ignored_keys = {21, 22, 23, 24, 25, 27, 28, 30, 103, 107, 108};
  double context_seconds = 1.0, tail = 0.05;
  int min_span = 10;
  double step_rate = 96;

  void check() const;  // throws InvalidInput naming the field out of range
  std::string to_json() const;
  // The options a to_json record names; throws InvalidInput starting with `where` for any other record.
  static HearingOptions from_json(const std::string& text, const std::string& where);
};

// W, row-major [bands × components]: bands = the piano's 88 semitones, bands ≤ components ≤ 96
// (one per key, then the noise's).
struct KeyTemplates {
  int bands = 0, components = 0;
  std::vector<float> w;
  // Throws InvalidInput starting with `where` unless the shape holds and every value is finite and ≥ 0.
  void check(const std::string& where) const;
};

// h_t of every step, [T × components], from semitone rows [T × stride] whose first
// `templates.bands` columns are S.
std::vector<float> key_activations(const float* semitone, int64_t T, int stride, const KeyTemplates& templates,
                                   const HearingOptions& options);

// The notes the activations [T × templates.components] hold (one key per band, the rest
// noise), sorted by start, then pitch; hand 0 until hands_in_context. Key k is MIDI lowest_midi + k.
std::vector<HeardNote> notes_from_activations(const std::vector<float>& activations, int64_t T,
                                              const KeyTemplates& templates, int lowest_midi,
                                              const HearingOptions& options);

// Each note's hand from the notes around it (above).
void hands_in_context(std::vector<HeardNote>& notes, const HearingOptions& options);

// The notes as network input, [T × (keys + 2)]: each hand's notes in keys / 2 bins of two
// semitones (the right hand's first), 0.6 (a velocity of 76 / 127) where one sounds; then the
// count of onsets at the step; then the count of bins sounding.
std::vector<float> notes_by_hand(const std::vector<HeardNote>& notes, int64_t T, int keys, int lowest_midi);

}  // namespace a2b::features
