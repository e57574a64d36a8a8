#pragma once
// The Python module's pieces, one file each: meshes (NumPy views of their arrays), scenes
// (their meshes, lights, materials and camera, edited in place), rendering (progress, Ctrl-C
// and cancel tokens) and colour (OCIO transforms, EXR and display images).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "penumbra/math.h"

// A Vec3 is a tuple of three floats to Python, and any sequence of three numbers from it.
namespace pybind11::detail {
template <>
struct type_caster<penumbra::Vec3> {
  PYBIND11_TYPE_CASTER(penumbra::Vec3, const_name("tuple[float, float, float]"));
  bool load(handle src, bool convert) {
    if (!src || isinstance<str>(src) || !PySequence_Check(src.ptr())) return false;
    const sequence seq = reinterpret_borrow<sequence>(src);
    if (seq.size() != 3) return false;
    float xyz[3];
    for (size_t i = 0; i < 3; ++i) {
      make_caster<float> c;
      if (!c.load(seq[i], convert)) return false;
      xyz[i] = cast_op<float>(c);
    }
    value = penumbra::Vec3(xyz[0], xyz[1], xyz[2]);
    return true;
  }
  static handle cast(penumbra::Vec3 v, return_value_policy, handle) {
    return make_tuple(v.x, v.y, v.z).release();
  }
};
}  // namespace pybind11::detail

namespace penumbra::python {
namespace py = pybind11;

void bind_mesh(py::module_& m);
void bind_scene(py::module_& m);
void bind_render(py::module_& m);
void bind_color(py::module_& m);

}  // namespace penumbra::python
