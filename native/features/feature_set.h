// The feature sets a model can name (DESIGN.md "Other feature sets") and the
// one function that computes the set a model names: MFCC-28 (the paper's,
// features/mfcc.h), the semitone spectrum (features/semitone.h), or both side
// by side (MFCC-28's 28 columns, then the semitone set's: timbre and pitch in
// one row). All have frame t centred at t / 96 s. A model file or dataset
// without a feature record is MFCC-28.
//
// One set is not computed from the sound alone: the piano's notes by hand
// (features/heard_notes.h, notes_by_hand), which a pair's second network reads
// (model/model.h, "A pair"). A dataset holds them from its takes' scores
// (scripts/feature_probe.py hands); a pair hears them in the semitone columns
// of its rows through its key templates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features/mfcc.h"
#include "features/semitone.h"

namespace a2b::features {

enum class Kind { mfcc28, semitone, mfcc28_semitone, notes_by_hand };

struct FeatureSpec {
  Kind kind = Kind::mfcc28;
  MfccOptions mfcc;          // when kind is mfcc28 or mfcc28_semitone
  SemitoneOptions semitone;  // when kind is semitone or mfcc28_semitone; notes_by_hand: its range of keys

  std::string name() const;  // "mfcc28" | "semitone" | "semitone-relative" | "mfcc28+semitone" | "notes-by-hand"
  int dim() const;
  // Whether a row's last two columns are the semitone set's onset strength
  // and loudness (what the violin's bow is planned from).
  bool ends_with_semitone() const { return kind == Kind::semitone || kind == Kind::mfcc28_semitone; }
  // The parameters as a JSON object, as model files and datasets record them.
  std::string to_json() const;
};

// The names `--features` takes, in one sentence for messages: "mfcc28, semitone, semitone-relative,
// mfcc28+semitone, notes-by-hand".
std::string feature_names();

// The set called `name` with its defaults for the instrument (the semitone
// set spans the instrument's range). Throws InvalidInput naming `option`.
FeatureSpec named(const std::string& name, const std::string& instrument, const std::string& option = "--features");

// The set a JSON record names. MFCC records must equal this a2b's MFCC-28
// (MfccOptions{}); a semitone record may carry any valid parameters. Throws
// InvalidInput starting with `where` when the record is not one of them.
FeatureSpec from_json(const std::string& json, const std::string& where);

// Compute the features this spec names: row-major [frames × spec.dim()] of
// samples at spec's sample rate (load_audio's), frame t at t / 96 s. Notes by
// hand are not computed from the sound alone: throws InvalidInput for them.
std::vector<float> compute(const FeatureSpec& spec, const float* samples, int64_t num_samples, int threads = 1);

}  // namespace a2b::features
