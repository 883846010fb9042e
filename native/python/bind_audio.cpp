// _a2b.load_audio, _a2b.mfcc, _a2b.audio_info, _a2b.feature_options, _a2b.hear_notes.
#include <cmath>
#include <string>
#include <vector>

#include "audio/audio.h"
#include "common/error.h"
#include "features/heard_notes.h"
#include "features/mfcc.h"
#include "python/bindings.h"

#include <pybind11/stl.h>

namespace a2b::python {
namespace {

py::tuple load_audio(const std::string& path) {
  Audio audio;
  {
    py::gil_scoped_release release;
    audio = a2b::load_audio(path);
  }
  if (!audio.warnings.empty()) {
    auto warn = py::module_::import("warnings").attr("warn");
    for (const auto& w : audio.warnings) warn(w);
  }
  const auto n = static_cast<py::ssize_t>(audio.samples.size());
  return py::make_tuple(to_numpy(std::move(audio.samples), {n}), audio.sample_rate);
}

py::array_t<float> mfcc(FloatArray samples, double rate, bool normalize, int threads) {
  if (samples.ndim() != 1)
    throw InvalidInput("mfcc: samples must be a 1-D array of mono samples, got " +
                       std::to_string(samples.ndim()) + " dimensions");
  std::vector<float> x(samples.data(), samples.data() + samples.size());
  std::vector<float> features;
  const Mfcc computer;
  {
    py::gil_scoped_release release;
    for (float v : x)
      if (!std::isfinite(v)) throw InvalidInput("mfcc: samples contain NaN or Inf");
    const AudioOptions options;
    if (!(rate >= options.limits.min_sample_rate && rate <= options.limits.max_sample_rate))
      throw InvalidInput("mfcc: rate " + std::to_string(rate) + " Hz is outside [4000, 768000]");
    if (rate != options.sample_rate) x = resample(x.data(), static_cast<int64_t>(x.size()), rate, options.sample_rate);
    if (normalize) normalize_loudness(x, options.target_rms, options.silence_rms);
    features = computer.compute(x.data(), static_cast<int64_t>(x.size()), threads);
  }
  const auto frames = static_cast<py::ssize_t>(features.size() / computer.dim());
  return to_numpy(std::move(features), {frames, computer.dim()});
}

py::dict audio_info(const std::string& path) {
  AudioInfo info;
  {
    py::gil_scoped_release release;
    info = probe_audio(path);
  }
  py::dict d;
  d["format"] = info.format;
  d["subtype"] = info.subtype;
  d["sample_rate"] = info.sample_rate;
  d["channels"] = info.channels;
  d["frames"] = info.frames;
  d["seconds"] = info.seconds();
  return d;
}

// The piano's heard notes (features/heard_notes.h) of semitone rows [T, >= bands] with templates
// [bands, components]: (activations [T, components], notes [(start, end, pitch, hand)], the by-hand roll).
py::tuple hear_notes(FloatArray semitone, FloatArray templates, int lowest_midi, int iterations, int analysis_every,
                     std::vector<int> ignored_keys) {
  if (semitone.ndim() != 2 || templates.ndim() != 2)
    throw InvalidInput("hear_notes: semitone and templates must be 2-D arrays");
  features::KeyTemplates w;
  w.bands = int(templates.shape(0)), w.components = int(templates.shape(1));
  w.w.assign(templates.data(), templates.data() + templates.size());
  w.check("hear_notes");
  if (semitone.shape(1) < w.bands) throw InvalidInput("hear_notes: semitone rows are narrower than the templates' bands");
  features::HearingOptions options;
  options.iterations = iterations;
  options.analysis_every = analysis_every;
  options.ignored_keys = std::move(ignored_keys);
  options.check();
  const int64_t T = semitone.shape(0);
  std::vector<float> activations, roll;
  std::vector<features::HeardNote> notes;
  {
    py::gil_scoped_release release;
    activations = features::key_activations(semitone.data(), T, int(semitone.shape(1)), w, options);
    notes = features::notes_from_activations(activations, T, w, lowest_midi, options);
    features::hands_in_context(notes, options);
    roll = features::notes_by_hand(notes, T, w.bands, lowest_midi);
  }
  py::list heard;
  for (const auto& n : notes) heard.append(py::make_tuple(n.start, n.end, n.pitch, n.hand));
  return py::make_tuple(to_numpy(std::move(activations), {py::ssize_t(T), w.components}), heard,
                        to_numpy(std::move(roll), {py::ssize_t(T), w.bands + 2}));
}

}  // namespace

void bind_audio(py::module_& m) {
  m.def("load_audio", &load_audio, py::arg("path"),
        "Decode an audio file to mono float32 at 44.1 kHz, loudness-normalised "
        "(whole-file RMS 0.1). Returns (samples, rate). Raises InvalidInput.");
  m.def("mfcc", &mfcc, py::arg("samples"), py::arg("rate"), py::arg("normalize") = true, py::arg("threads") = 1,
        "MFCC-28 at 96 Hz of mono samples: [logE, c1..c13, dlogE, dc1..dc13], float32 [T, 28]. "
        "Resamples to 44.1 kHz if needed and, unless normalize=False, normalises loudness as "
        "load_audio does. Raises InvalidInput.");
  m.def("feature_options", [] { return py::module_::import("json").attr("loads")(Mfcc().options().to_json()); },
        "The MFCC parameters as a dict, as recorded with features and models.");
  m.def("audio_info", &audio_info, py::arg("path"),
        "Header facts of an audio file: format, subtype, sample_rate, channels, frames, seconds.");
  m.def("hear_notes", &hear_notes, py::arg("semitone"), py::arg("templates"), py::arg("lowest_midi") = 21,
        py::arg("iterations") = features::HearingOptions{}.iterations,
        py::arg("analysis_every") = features::HearingOptions{}.analysis_every,
        py::arg("ignored_keys") = features::HearingOptions{}.ignored_keys,
        "The piano notes the semitone rows [T, >= bands] hold, by the key templates [bands, components] "
        "(features/heard_notes.h): (activations [T, components], [(start step, end step, pitch, hand 0 "
        "right / 1 left)], the by-hand roll [T, bands + 2]). Raises InvalidInput.");
}

}  // namespace a2b::python
