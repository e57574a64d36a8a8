// The extension module penumbra._penumbra; the package penumbra (python/penumbra/) wraps it.

#include "bindings.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/version.h"

PYBIND11_MODULE(_penumbra, m) {
  namespace py = pybind11;
  using namespace penumbra::python;
  m.doc() = "Penumbra's C++ core; use the package `penumbra`.";
  m.attr("__version__") = PENUMBRA_VERSION_STRING;

  // Penumbra's exceptions as Python's: Error (a RuntimeError), InputError for anything a user
  // gave (also a ValueError), CancelledError.
  static py::exception<penumbra::Error> error(m, "Error", PyExc_RuntimeError);
  static py::handle input_error = PyErr_NewExceptionWithDoc(
      "penumbra.InputError",
      "Bad input: a missing or malformed file, a parameter out of range. The message names the "
      "file and element.",
      py::make_tuple(error, py::handle(PyExc_ValueError)).ptr(), nullptr);
  static py::handle cancelled_error = PyErr_NewExceptionWithDoc(
      "penumbra.CancelledError", "A render stopped by its CancelToken.", error.ptr(), nullptr);
  m.attr("InputError") = input_error;
  m.attr("CancelledError") = cancelled_error;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const penumbra::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const penumbra::CancelledError& e) {
      PyErr_SetString(cancelled_error.ptr(), e.what());
    } catch (const penumbra::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  // Sky maps and textures in scene files: EXR and PNG readers, as the command line has them.
  penumbra::color::register_image_readers();

  bind_mesh(m);
  bind_scene(m);
  bind_render(m);
  bind_color(m);
}
