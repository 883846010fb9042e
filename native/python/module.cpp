// _a2b: the Python face of the core, for the Blender add-on and for tests.
// Arrays are copied in while the GIL is held, computed with it released, and
// returned as fresh NumPy arrays. a2b::InvalidInput becomes a2b.InvalidInput
// (a ValueError); any other a2b::Error becomes a2b.Error (a RuntimeError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <vector>

#include "audio/audio.h"
#include "common/error.h"
#include "common/version.h"
#include "features/mfcc.h"

namespace py = pybind11;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

py::array_t<float> to_numpy(std::vector<float>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<float>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>(shape, owned->data(), free_when_done);
}

py::tuple load_audio(const std::string& path) {
  a2b::Audio audio;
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
    throw a2b::InvalidInput("mfcc: samples must be a 1-D array of mono samples, got " +
                            std::to_string(samples.ndim()) + " dimensions");
  std::vector<float> x(samples.data(), samples.data() + samples.size());
  std::vector<float> features;
  const a2b::Mfcc computer;
  {
    py::gil_scoped_release release;
    for (float v : x)
      if (!std::isfinite(v)) throw a2b::InvalidInput("mfcc: samples contain NaN or Inf");
    const a2b::AudioOptions options;
    if (!(rate >= options.limits.min_sample_rate && rate <= options.limits.max_sample_rate))
      throw a2b::InvalidInput("mfcc: rate " + std::to_string(rate) + " Hz is outside [4000, 768000]");
    if (rate != options.sample_rate) x = a2b::resample(x.data(), x.size(), rate, options.sample_rate);
    if (normalize) a2b::normalize_loudness(x, options.target_rms, options.silence_rms);
    features = computer.compute(x.data(), static_cast<int64_t>(x.size()), threads);
  }
  const auto frames = static_cast<py::ssize_t>(features.size() / computer.dim());
  return to_numpy(std::move(features), {frames, computer.dim()});
}

}  // namespace

PYBIND11_MODULE(_a2b, m) {
  m.doc() = "a2b native core: audio to body dynamics";
  m.attr("__version__") = A2B_VERSION;
  m.attr("PYTHON_VERSION") = std::to_string(PY_MAJOR_VERSION) + "." + std::to_string(PY_MINOR_VERSION);

  static py::exception<a2b::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<a2b::InvalidInput> invalid(m, "InvalidInput", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const a2b::InvalidInput& e) {
      invalid(e.what());
    } catch (const a2b::Error& e) {
      error(e.what());
    }
  });

  m.def("load_audio", &load_audio, py::arg("path"),
        "Decode an audio file to mono float32 at 44.1 kHz, loudness-normalised "
        "(whole-file RMS 0.1). Returns (samples, rate).");
  m.def("mfcc", &mfcc, py::arg("samples"), py::arg("rate"), py::arg("normalize") = true,
        py::arg("threads") = 1,
        "MFCC-28 at 96 Hz of mono samples: [logE, c1..c13, dlogE, dc1..dc13], "
        "float32 [T, 28]. Resamples to 44.1 kHz if needed and, unless normalize=False, "
        "normalises loudness as load_audio does.");
  m.def("feature_options", [] {
    return py::module_::import("json").attr("loads")(a2b::Mfcc().options().to_json());
  }, "The MFCC parameters as a dict, as recorded with features and models.");
  m.def("audio_info", [](const std::string& path) {
    a2b::AudioInfo info;
    {
      py::gil_scoped_release release;
      info = a2b::probe_audio(path);
    }
    py::dict d;
    d["format"] = info.format;
    d["subtype"] = info.subtype;
    d["sample_rate"] = info.sample_rate;
    d["channels"] = info.channels;
    d["frames"] = info.frames;
    d["seconds"] = info.seconds();
    return d;
  }, py::arg("path"), "Header facts of an audio file: format, rate, channels, duration.");
}
