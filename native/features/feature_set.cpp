#include "features/feature_set.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/huge_pages.h"

namespace a2b::features {

namespace {
constexpr const char* kBoth = "mfcc28+semitone";
constexpr const char* kNotes = "notes-by-hand";
}

std::string FeatureSpec::name() const {
  if (kind == Kind::mfcc28) return "mfcc28";
  if (kind == Kind::mfcc28_semitone) return kBoth;
  if (kind == Kind::notes_by_hand) return kNotes;
  return semitone.relative ? "semitone-relative" : "semitone";
}

int FeatureSpec::dim() const {
  const int mfcc_dim = 2 * mfcc.num_ceps;
  if (kind == Kind::mfcc28) return mfcc_dim;
  if (kind == Kind::notes_by_hand) return semitone.num_bands() + 2;
  return kind == Kind::semitone ? semitone.dim() : mfcc_dim + semitone.dim();
}

std::string FeatureSpec::to_json() const {
  if (kind == Kind::mfcc28) return mfcc.to_json();
  if (kind == Kind::semitone) return semitone.to_json();
  nlohmann::json j;
  if (kind == Kind::notes_by_hand) {
    j["algorithm"] = kNotes;
    j["frame_rate"] = semitone.frame_rate;
    j["lowest_midi"] = semitone.lowest_midi;
    j["highest_midi"] = semitone.highest_midi;
    j["order"] = "per hand (right, then left) a bin of two semitones each, velocity / 127 where a note sounds; "
                 "onsets at the step; bins sounding";
    j["from"] = "a take's score (trained on); the sound, through a pair's key templates (baked)";
    return j.dump();
  }
  j["algorithm"] = "concatenation";
  j["parts"] = {nlohmann::json::parse(mfcc.to_json()), nlohmann::json::parse(semitone.to_json())};
  return j.dump();
}

std::string feature_names() { return std::string("mfcc28, semitone, semitone-relative, ") + kBoth + ", " + kNotes; }

FeatureSpec named(const std::string& name, const std::string& instrument, const std::string& option) {
  FeatureSpec s;
  if (name == "mfcc28") return s;
  if (name == kNotes) {
    if (instrument != "piano") throw InvalidInput("option " + option + ": " + kNotes + " is the piano's (two hands on keys)");
    s.kind = Kind::notes_by_hand;
    s.semitone = SemitoneOptions::for_instrument(instrument);
    return s;
  }
  if (name == "semitone" || name == "semitone-relative" || name == kBoth) {
    s.kind = name == kBoth ? Kind::mfcc28_semitone : Kind::semitone;
    s.semitone = SemitoneOptions::for_instrument(instrument);
    s.semitone.relative = name == "semitone-relative";
    return s;
  }
  throw InvalidInput("option " + option + ": '" + name + "' is not one of " + feature_names());
}

FeatureSpec from_json(const std::string& text, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw InvalidInput(where + ": the feature record is not JSON");
  }
  const std::string algorithm = j.is_object() && j.contains("algorithm") && j["algorithm"].is_string()
                                    ? j["algorithm"].get<std::string>()
                                    : "";
  FeatureSpec s;
  if (algorithm == "concatenation") {
    // MFCC-28, then a plain semitone set: the one concatenation named() makes.
    if (!j.contains("parts") || !j["parts"].is_array() || j["parts"].size() != 2)
      throw InvalidInput(where + ": the concatenated feature record does not have two parts");
    const FeatureSpec first = from_json(j["parts"][0].dump(), where);
    const FeatureSpec second = from_json(j["parts"][1].dump(), where);
    if (first.kind != Kind::mfcc28 || second.kind != Kind::semitone || second.semitone.relative)
      throw InvalidInput(where + ": the concatenated feature record is not MFCC-28 then the semitone set");
    s.kind = Kind::mfcc28_semitone;
    s.semitone = second.semitone;
    return s;
  }
  if (algorithm == kNotes) {
    s = named(kNotes, "piano");
    if (j != nlohmann::json::parse(s.to_json()))
      throw InvalidInput(where + ": the notes-by-hand record names a variant this a2b does not read");
    return s;
  }
  if (algorithm == "kaldi-mfcc") {
    if (j != nlohmann::json::parse(MfccOptions{}.to_json()))
      throw InvalidInput(where + ": its MFCC parameters differ from this a2b's MFCC-28");
    return s;
  }
  if (algorithm == "semitone-spectrum") {
    s.kind = Kind::semitone;
    SemitoneOptions& o = s.semitone;
    try {
      o.sample_rate = j.at("sample_rate").get<double>();
      o.frame_rate = j.at("frame_rate").get<double>();
      o.fft_size = j.at("fft_size").get<int>();
      o.lowest_midi = j.at("lowest_midi").get<int>();
      o.highest_midi = j.at("highest_midi").get<int>();
      o.input_scale = j.at("input_scale").get<double>();
      o.analysis_every = j.at("analysis_every").get<int>();
      if (!j.contains("relative")) j["relative"] = false;  // records written before the relative variant
      o.relative = j.at("relative").get<bool>();
    } catch (const nlohmann::json::exception&) {
      throw InvalidInput(where + ": the semitone feature record lacks a parameter or has one of the wrong type");
    }
    try {
      o.check();
    } catch (const InvalidInput& e) {
      throw InvalidInput(where + ": " + e.what());
    }
    if (j != nlohmann::json::parse(o.to_json()))
      throw InvalidInput(where + ": the semitone feature record names a variant this a2b does not compute");
    return s;
  }
  throw InvalidInput(where + ": the feature set '" + algorithm + "' is not one this a2b computes (" +
                     feature_names() + ")");
}

std::vector<float> compute(const FeatureSpec& spec, const float* samples, int64_t num_samples, int threads) {
  if (spec.kind == Kind::notes_by_hand)
    throw InvalidInput(std::string(kNotes) + " are heard only by a pair of networks (a2b model pair), not from the "
                       "sound alone");
  if (spec.kind == Kind::semitone) return SemitoneSpectrum(spec.semitone).compute(samples, num_samples, threads);
  if (spec.kind == Kind::mfcc28) return Mfcc(spec.mfcc).compute(samples, num_samples, threads);
  // Both parts are written in place, side by side in each row: no copy of either.
  const Mfcc mfcc(spec.mfcc);
  const SemitoneSpectrum tones(spec.semitone);
  const int64_t a = mfcc.dim(), b = spec.semitone.dim(), frames = mfcc.num_frames(num_samples);
  if (tones.num_frames(num_samples) != frames) throw Error("the MFCC and semitone frame counts differ");
  std::vector<float> out;
  reserve_in_huge_pages(out, static_cast<size_t>(frames * (a + b)));
  out.resize(static_cast<size_t>(frames * (a + b)));
  mfcc.compute_into(samples, num_samples, threads, out.data(), a + b);
  tones.compute_into(samples, num_samples, threads, out.data() + a, a + b);
  return out;
}

}  // namespace a2b::features
