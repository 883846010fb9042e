// _a2b: the Python face of the core, for the Blender add-on and for tests.
// Arrays are copied in while the GIL is held, computed with it released, and
// returned as fresh NumPy arrays. a2b::InvalidInput becomes _a2b.InvalidInput
// (a ValueError); any other a2b::Error becomes _a2b.Error (a RuntimeError).
#include <string>

#include "common/error.h"
#include "common/version.h"
#include "python/bindings.h"

PYBIND11_MODULE(_a2b, m) {
  namespace py = pybind11;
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

  a2b::python::bind_audio(m);
  a2b::python::bind_bake(m);
  a2b::python::bind_model(m);
  a2b::python::bind_motion(m);
  a2b::python::bind_rig(m);
}
