// _a2b.Model (inference from a model file) and _a2b.lstm_loss_and_grads (the
// training pass, exposed so that tests can hold it against torch autograd).
#include <map>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "common/error.h"
#include "model/model.h"
#include "python/bindings.h"
#include "train/lstm_train.h"

namespace a2b::python {
namespace {

std::vector<float> features_in(const FloatArray& f, int dim, int64_t* T) {
  if (f.ndim() != 2 || f.shape(1) != dim) {
    std::string shape;
    for (py::ssize_t i = 0; i < f.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(f.shape(i));
    throw InvalidInput("features must be a [T, " + std::to_string(dim) + "] array, got shape [" + shape + "]");
  }
  *T = f.shape(0);
  return std::vector<float>(f.data(), f.data() + f.size());
}

InferenceOptions options(int threads, bool sequential, int warmup) {
  if (threads < 1 || threads > 256) throw InvalidInput("threads must be in [1, 256], got " + std::to_string(threads));
  if (warmup < 0) throw InvalidInput("warmup must be ≥ 0, got " + std::to_string(warmup));
  InferenceOptions o;
  o.threads = threads;
  o.sequential = sequential;
  o.warmup_steps = warmup;
  return o;
}

// Model::forward or Model::predict on a features array, the GIL released while it computes.
template <class Method>
std::vector<float> run_without_gil(const Model& m, Method method, const FloatArray& features, int threads,
                                   bool sequential, int warmup, int64_t* T) {
  std::vector<float> f = features_in(features, m.features.dim(), T);
  py::gil_scoped_release release;
  return (m.*method)(f.data(), *T, options(threads, sequential, warmup));
}

py::tuple loss_and_grads(const py::dict& weights, FloatArray x, FloatArray target, FloatArray mask, float dropout,
                         uint64_t seed) {
  if (x.ndim() != 3 || target.ndim() != 3 || mask.ndim() != 2)
    throw InvalidInput("x must be [B, T, I], target [B, T, k] and mask [B, T]");
  const int B = static_cast<int>(x.shape(0)), T = static_cast<int>(x.shape(1)), I = static_cast<int>(x.shape(2));
  const int K = static_cast<int>(target.shape(2));
  if (target.shape(0) != B || target.shape(1) != T || mask.shape(0) != B || mask.shape(1) != T)
    throw InvalidInput("x, target and mask disagree in batch or time");
  if (!weights.contains("lstm.weight_hh_l0")) throw InvalidInput("weights lack 'lstm.weight_hh_l0'");
  FloatArray whh = py::cast<FloatArray>(weights["lstm.weight_hh_l0"]);
  if (whh.ndim() != 2 || whh.shape(0) != 4 * whh.shape(1)) throw InvalidInput("lstm.weight_hh_l0 must be [4H, H]");
  const int H = static_cast<int>(whh.shape(1));
  Network net;
  net.input = I, net.hidden = H, net.output = K;
  net.bidirectional = weights.contains("lstm.weight_ih_l0_reverse");  // as torch's state_dict names it
  for (NetworkTensor& t : net.tensors()) {
    if (!weights.contains(t.name.c_str())) throw InvalidInput("weights lack '" + t.name + "'");
    FloatArray a = py::cast<FloatArray>(weights[t.name.c_str()]);
    size_t count = 1;
    for (int64_t d : t.shape) count *= static_cast<size_t>(d);
    if (static_cast<size_t>(a.size()) != count)
      throw InvalidInput("weights '" + t.name + "' has " + std::to_string(a.size()) + " values, expected " +
                         std::to_string(count));
    t.values->assign(a.data(), a.data() + a.size());
  }
  train::Batch batch;
  batch.size = B, batch.steps = T;
  batch.x.assign(x.data(), x.data() + x.size());
  batch.target.assign(target.data(), target.data() + target.size());
  batch.mask.assign(mask.data(), mask.data() + mask.size());
  Network grad;
  float loss = 0;
  {
    py::gil_scoped_release release;
    train::LstmTrainer trainer(I, H, K, net.bidirectional);
    loss = trainer.loss_and_gradients(net, batch, dropout, seed, &grad);
  }
  py::dict g;
  for (NetworkTensor& t : grad.tensors())
    g[t.name.c_str()] = to_numpy(std::move(*t.values), std::vector<py::ssize_t>(t.shape.begin(), t.shape.end()));
  return py::make_tuple(loss, g);
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<Model>(m, "Model", "A model file: the LSTM, its normalisation, delay and PCA (DESIGN.md, 'Model file').")
      .def(py::init([](const std::string& path) {
             py::gil_scoped_release release;
             return load_model(path);
           }),
           py::arg("path"), "Reads and validates a .safetensors model. Raises InvalidInput naming the file.")
      .def_readonly("path", &Model::path)
      .def_property_readonly("hidden", [](const Model& m) { return m.net.hidden; })
      .def_property_readonly("bidirectional", [](const Model& m) { return m.net.bidirectional; })
      .def_property_readonly("k", &Model::k)
      .def_readonly("delay_steps", &Model::delay_steps)
      .def_readonly("metadata", &Model::metadata)
      .def(
          "forward",
          [](const Model& m, FloatArray features, int threads, bool sequential, int warmup) {
            int64_t T = 0;
            std::vector<float> y = run_without_gil(m, &Model::forward, features, threads, sequential, warmup, &T);
            return to_numpy(std::move(y), {static_cast<py::ssize_t>(T), m.k()});
          },
          py::arg("features"), py::arg("threads") = 1, py::arg("sequential") = false,
          py::arg("warmup") = kDefaultWarmupSteps,
          "Normalised network outputs [T, k] for features [T, D] of the model's set (z-normalised inside; no delay); "
          "a pair's: its MFCC-28 network's.")
      .def(
          "predict",
          [](const Model& m, FloatArray features, int threads, bool sequential, int warmup) {
            int64_t T = 0;
            std::vector<float> k = run_without_gil(m, &Model::predict, features, threads, sequential, warmup, &T);
            return to_numpy(std::move(k), {static_cast<py::ssize_t>(T), kNumKeypoints, 2});
          },
          py::arg("features"), py::arg("threads") = 1, py::arg("sequential") = false,
          py::arg("warmup") = kDefaultWarmupSteps,
          "Keypoints [T, 50, 2] in pixels of a 1920x1080 frame for features [T, D] of the model's set at 96 Hz, "
          "delay applied; a pair's the mean of its two networks'.");
  m.def("lstm_loss_and_grads", &loss_and_grads, py::arg("weights"), py::arg("x"), py::arg("target"), py::arg("mask"),
        py::arg("dropout") = 0.0f, py::arg("seed") = 0,
        "Masked mean squared error of LSTM+Linear on a batch and its gradients (dict by PyTorch tensor name; "
        "bidirectional when the weights hold the *_reverse tensors). "
        "x [B, T, I] normalised inputs, target [B, T, k], mask [B, T] of 0/1.");
}

}  // namespace a2b::python
