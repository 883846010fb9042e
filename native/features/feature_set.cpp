#include "features/feature_set.h"

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace a2b::features {

std::string FeatureSpec::name() const {
  if (kind == Kind::mfcc28) return "mfcc28";
  return semitone.relative ? "semitone-relative" : "semitone";
}

int FeatureSpec::dim() const { return kind == Kind::semitone ? semitone.dim() : 2 * mfcc.num_ceps; }

std::string FeatureSpec::to_json() const { return kind == Kind::semitone ? semitone.to_json() : mfcc.to_json(); }

std::string feature_names() { return "mfcc28, semitone, semitone-relative"; }

FeatureSpec named(const std::string& name, const std::string& instrument, const std::string& option) {
  FeatureSpec s;
  if (name == "mfcc28") return s;
  if (name == "semitone" || name == "semitone-relative") {
    s.kind = Kind::semitone;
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
  if (spec.kind == Kind::semitone) return SemitoneSpectrum(spec.semitone).compute(samples, num_samples, threads);
  return Mfcc(spec.mfcc).compute(samples, num_samples, threads);
}

}  // namespace a2b::features
