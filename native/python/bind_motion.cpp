// _a2b.reduce_keys: the core's key reduction (motion/key_reduction.h), so that
// the add-on's Actions and the CLI's glTF thin their keys the same way.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "motion/key_reduction.h"
#include "python/bindings.h"

namespace a2b::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::dict reduce_keys(const DoubleArray& values, const std::string& kind, double tolerance_degrees,
                     double tolerance_distance, bool bezier, int step, bool drop_constant) {
  if (values.ndim() != 2 || values.shape(0) < 1 || values.shape(1) < 1)
    throw InvalidInput("reduce_keys: values must be a [frames, components] array, got " + std::to_string(values.ndim()) +
                       " dimensions");
  if (kind != "rotation" && kind != "location")
    throw InvalidInput("reduce_keys: kind must be 'rotation' or 'location', got '" + kind + "'");
  const int64_t F = values.shape(0);
  const int n = static_cast<int>(values.shape(1));
  if (kind == "rotation" && n != 4)
    throw InvalidInput("reduce_keys: a rotation has 4 components (w, x, y, z), got " + std::to_string(n));
  std::vector<double> v(values.data(), values.data() + values.size());
  motion::KeyReductionOptions o;
  o.tolerance_degrees = tolerance_degrees;
  o.tolerance_distance = tolerance_distance;
  o.bezier = bezier;
  o.step = step;
  o.drop_constant = drop_constant;
  motion::ReducedKeys r;
  {
    py::gil_scoped_release release;
    r = kind == "rotation" ? motion::reduce_rotation_keys(v, F, o) : motion::reduce_vector_keys(v, F, n, o);
  }
  py::dict d;
  py::array_t<int64_t> keys(static_cast<py::ssize_t>(r.keys.size()));
  std::copy(r.keys.begin(), r.keys.end(), keys.mutable_data());
  py::array_t<double> slopes({static_cast<py::ssize_t>(r.keys.size()), static_cast<py::ssize_t>(n)});
  std::copy(r.slopes.begin(), r.slopes.end(), slopes.mutable_data());
  d["keys"] = keys;
  d["slopes"] = slopes;
  d["constant"] = std::vector<bool>(r.constant.begin(), r.constant.end());
  d["max_deviation"] = r.max_deviation;
  return d;
}

}  // namespace

void bind_motion(py::module_& m) {
  m.def("reduce_keys", &reduce_keys, py::arg("values"), py::arg("kind") = "rotation",
        py::arg("tolerance_degrees") = 0.5, py::arg("tolerance_distance") = 1e-4, py::arg("bezier") = true,
        py::arg("step") = 1, py::arg("drop_constant") = true,
        "Thins a channel group keyed on every frame, values [frames, components] (a rotation: w, x, y, z), to "
        "the keys within the tolerance under linear or Bezier (cubic Hermite, the baked slopes as tangents) "
        "interpolation; keys only on every step-th frame. Returns {'keys': kept frame indices, 'slopes': "
        "[keys, components] per-frame slopes for the Bezier handles, 'constant': per component, 'max_deviation': "
        "degrees or distance over every frame}.");
}

}  // namespace a2b::python
