// penumbra.Mesh: a triangle mesh whose arrays are NumPy views (array_views.h); read_mesh and
// write_mesh.

#include <pybind11/stl.h>

#include <cstring>

#include "array_views.h"
#include "bindings.h"
#include "mesh_access.h"
#include "penumbra/error.h"
#include "penumbra/mesh.h"
#include "penumbra/mesh_io.h"

namespace penumbra::python {
namespace {

// Rows of `columns` numbers from an array of shape (n, columns) (None or an empty array: none),
// as elements T of `columns` Scalars each. Throws InputError naming `what`.
template <class T, class Scalar>
std::vector<T> rows_of(const py::object& array, size_t columns, const char* what) {
  std::vector<T> out;
  if (array.is_none()) return out;
  const auto a = py::array_t<Scalar, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a) throw InputError(std::string(what) + ": not an array of numbers");
  if (a.size() == 0) return out;
  if (a.ndim() != 2 || size_t(a.shape(1)) != columns)
    throw InputError(std::string(what) + ": an array of shape (n, " + std::to_string(columns) +
                     ") is needed, not one of " + std::to_string(a.ndim()) + " dimensions" +
                     (a.ndim() == 2 ? " and " + std::to_string(a.shape(1)) + " columns" : ""));
  out.resize(size_t(a.shape(0)));
  std::memcpy(static_cast<void*>(out.data()), a.data(), out.size() * sizeof(T));
  return out;
}

std::vector<std::array<uint32_t, 3>> triangles_of(const py::object& array) {
  // Indices may come as any integer type: read as int64, negative and too large ones refused.
  const auto wide = rows_of<std::array<int64_t, 3>, int64_t>(array, 3, "indices");
  std::vector<std::array<uint32_t, 3>> out(wide.size());
  for (size_t t = 0; t < wide.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int64_t v = wide[t][size_t(k)];
      if (v < 0 || v > int64_t(UINT32_MAX))
        throw InputError("indices: index " + std::to_string(v) + " out of range");
      out[t][size_t(k)] = uint32_t(v);
    }
  return out;
}

TriangleMesh make_mesh(const py::object& positions, const py::object& indices,
                       const py::object& normals, const py::object& colors,
                       const py::object& texcoords) {
  const std::vector<Vec3> p = rows_of<Vec3, float>(positions, 3, "positions");
  const std::vector<std::array<uint32_t, 3>> t = triangles_of(indices);
  const std::vector<Vec3> n = rows_of<Vec3, float>(normals, 3, "normals");
  if (!n.empty() && n.size() != p.size())
    throw InputError("normals: " + std::to_string(n.size()) + " for " + std::to_string(p.size()) +
                     " positions");
  TriangleMesh mesh =
      make_triangle_mesh(reinterpret_cast<const float*>(p.data()), p.size(),
                         reinterpret_cast<const uint32_t*>(t.data()), t.size(),
                         n.empty() ? nullptr : reinterpret_cast<const float*>(n.data()));
  mesh.colors = rows_of<Vec3, float>(colors, 3, "colors");
  mesh.texcoords = rows_of<TexCoord, float>(texcoords, 2, "texcoords");
  for (const auto& [count, what] :
       {std::pair{mesh.colors.size(), "colors"}, std::pair{mesh.texcoords.size(), "texcoords"}})
    if (count != 0 && count != p.size())
      throw InputError(std::string(what) + ": " + std::to_string(count) + " for " +
                       std::to_string(p.size()) + " positions");
  return mesh;
}

}  // namespace

void retire_arrays(TriangleMesh& mesh) {
  retire(mesh.positions);
  retire(mesh.normals);
  retire(mesh.colors);
  retire(mesh.texcoords);
  retire(mesh.triangles);
}

template <class Owner>
void def_mesh_arrays(py::class_<Owner>& c) {
  using Access = MeshAccess<Owner>;
  c.def_property(
       "positions",
       [](py::object self) { return view_of<float>(Access::mesh(self).positions, 3, self); },
       [](py::object self, const py::object& a) {
         replace(Access::mesh(self).positions, rows_of<Vec3, float>(a, 3, "positions"));
       },
       "Vertex positions, float32 (n, 3): a view of the mesh's own array (no copy); writing to it "
       "edits the mesh.")
      .def_property(
          "normals",
          [](py::object self) { return view_of<float>(Access::mesh(self).normals, 3, self); },
          [](py::object self, const py::object& a) {
            replace(Access::mesh(self).normals, rows_of<Vec3, float>(a, 3, "normals"));
          },
          "Unit vertex normals, float32 (n, 3), or empty (a scene computes them).")
      .def_property(
          "colors",
          [](py::object self) { return view_of<float>(Access::mesh(self).colors, 3, self); },
          [](py::object self, const py::object& a) {
            replace(Access::mesh(self).colors, rows_of<Vec3, float>(a, 3, "colors"));
          },
          "Linear RGB vertex tints in [0, 1], float32 (n, 3), or empty.")
      .def_property(
          "texcoords",
          [](py::object self) { return view_of<float>(Access::mesh(self).texcoords, 2, self); },
          [](py::object self, const py::object& a) {
            replace(Access::mesh(self).texcoords, rows_of<TexCoord, float>(a, 2, "texcoords"));
          },
          "Texture coordinates (u, v), float32 (n, 2), or empty.")
      .def_property(
          "indices",
          [](py::object self) { return view_of<uint32_t>(Access::mesh(self).triangles, 3, self); },
          [](py::object self, const py::object& a) {
            replace(Access::mesh(self).triangles, triangles_of(a));
          },
          "Triangles as vertex indices, uint32 (m, 3).")
      .def_property_readonly("vertex_count",
                             [](py::object self) { return Access::mesh(self).vertex_count(); })
      .def_property_readonly("triangle_count",
                             [](py::object self) { return Access::mesh(self).triangle_count(); })
      .def_property_readonly(
          "bounds",
          [](py::object self) {
            const Bounds3 b = Access::mesh(self).bounds();
            return py::make_tuple(b.lo, b.hi);
          },
          "((x, y, z) lowest, (x, y, z) highest) corner of the vertices' box.")
      .def(
          "compute_normals",
          [](py::object self) {
            TriangleMesh& mesh = Access::mesh(self);
            replace(mesh.normals, compute_vertex_normals(mesh));
          },
          "Sets the normals to area-weighted smooth vertex normals.");
}
template void def_mesh_arrays(py::class_<SceneMesh>&);

void bind_mesh(py::module_& m) {
  py::class_<TriangleMesh> mesh(m, "Mesh", R"(An indexed triangle mesh.

Its arrays (positions, normals, colors, texcoords, indices) are NumPy views of the mesh's own
memory: reading them copies nothing, writing into them edits the mesh. Assigning an array of
another length replaces the mesh's; views taken before stay readable (of the old values).)");
  mesh.def(py::init(&make_mesh), py::arg("positions"), py::arg("indices"),
           py::arg("normals") = py::none(), py::arg("colors") = py::none(),
           py::arg("texcoords") = py::none(),
           R"(A mesh from arrays: positions (n, 3), indices (m, 3) of integers in [0, n), and
optionally normals (n, 3), colors (n, 3) and texcoords (n, 2). Normals are computed when not
given. Raises InputError for a bad shape, an index out of range or a non-finite value.)")
      .def(
          "copy", [](const TriangleMesh& self) { return TriangleMesh(self); }, "A deep copy.")
      .def("__repr__", [](const TriangleMesh& self) {
        return "<penumbra.Mesh: " + std::to_string(self.vertex_count()) + " vertices, " +
               std::to_string(self.triangle_count()) + " triangles>";
      });
  def_mesh_arrays(mesh);

  m.def(
      "read_mesh",
      [](const std::string& path, std::optional<float> smooth_angle, bool flat, bool file_normals) {
        MeshReadOptions options;
        options.use_file_normals = file_normals;
        options.smoothing.smooth_angle_degrees = smooth_angle;
        options.smoothing.flat = flat;
        py::gil_scoped_release unlocked;
        return read_mesh(path, options);
      },
      py::arg("path"), py::kw_only(), py::arg("smooth_angle") = py::none(), py::arg("flat") = false,
      py::arg("file_normals") = true,
      R"(Reads a mesh file (OBJ, PLY, OFF, STL, OM, glTF: by its extension) as one triangle mesh.

smooth_angle: the crease angle in degrees for a mesh without normals of its own (default: auto);
flat: facet normals, the file's ignored; file_normals=False ignores the file's normals.
Raises InputError naming the file.)");
  m.def(
      "write_mesh",
      [](const TriangleMesh& mesh, const std::string& path) {
        py::gil_scoped_release unlocked;
        write_mesh(mesh, path);
      },
      py::arg("mesh"), py::arg("path"),
      "Writes the mesh to `path` (OBJ, PLY, OFF, STL or OM, by its extension), atomically.");
}

}  // namespace penumbra::python
