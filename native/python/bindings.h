// Shared pieces of the _a2b module: each area of the core binds itself in a
// file of its own (bind_audio.cpp, …) through one `bind_*` function that
// module.cpp calls.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

namespace a2b::python {

namespace py = pybind11;

// Input arrays: float32, C order, converted from anything array-like.
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// Hands a vector to NumPy without copying; NumPy frees it.
inline py::array_t<float> to_numpy(std::vector<float>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<float>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>(shape, owned->data(), free_when_done);
}

void bind_audio(py::module_& m);
void bind_bake(py::module_& m);
void bind_model(py::module_& m);
void bind_motion(py::module_& m);
void bind_rig(py::module_& m);

}  // namespace a2b::python
