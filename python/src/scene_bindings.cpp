// penumbra.Scene and what it holds: Camera, Material, the light types, SceneMesh; load_scene.
// A scene's lists are reached by index (_mesh(i), _light(i), _material(i)): the Python layer
// (penumbra/_items.py) wraps them in list-like views whose items look their element up at each
// use, so that no Python object keeps a pointer into a vector that may have grown since.

#include <pybind11/stl.h>

#include "bindings.h"
#include "mesh_access.h"
#include "penumbra/error.h"
#include "penumbra/scene_loader.h"
#include "penumbra/stopwatch.h"
#include "python_scene.h"

namespace penumbra::python {
namespace {

size_t checked_index(size_t count, long i, const char* what) {
  if (i < 0) i += long(count);
  if (i < 0 || size_t(i) >= count) throw py::index_error(std::string(what) + " index out of range");
  return size_t(i);
}

// The three per-list methods: _NAME_count, _NAME(i), _set_NAME(i, v), _insert_NAME(i, v),
// _remove_NAME(i). `before_drop` runs on an element about to be replaced or removed.
template <class T, class BeforeDrop>
void def_list(py::class_<PythonScene>& c, const char* name, std::vector<T> Scene::*list,
              BeforeDrop before_drop) {
  const std::string n = name;
  c.def(("_" + n + "_count").c_str(), [list](PythonScene& s) { return (s.*list).size(); });
  c.def(("_" + n).c_str(),
        [list, name](PythonScene& s, long i) -> T& {
          return (s.*list)[checked_index((s.*list).size(), i, name)];
        },
        py::return_value_policy::reference_internal);
  c.def(("_set_" + n).c_str(), [list, name, before_drop](PythonScene& s, long i, const T& v) {
    T& slot = (s.*list)[checked_index((s.*list).size(), i, name)];
    before_drop(slot);
    slot = v;
  });
  c.def(("_insert_" + n).c_str(), [list](PythonScene& s, long i, const T& v) {
    std::vector<T>& l = s.*list;
    const long count = long(l.size());
    if (i < 0) i = std::max(0L, i + count);
    l.insert(l.begin() + std::min(i, count), v);  // moving elements keeps the arrays' memory
  });
  c.def(("_remove_" + n).c_str(), [list, name, before_drop](PythonScene& s, long i) {
    std::vector<T>& l = s.*list;
    const size_t at = checked_index(l.size(), i, name);
    before_drop(l[at]);
    l.erase(l.begin() + long(at));
  });
}

UpAxis up_named(const std::string& name) {
  std::string lower;
  for (char ch : name) lower += char(std::tolower(static_cast<unsigned char>(ch)));
  if (const std::optional<UpAxis> up = up_axis_named(lower)) return *up;
  throw InputError("up='" + name + "': not an axis (x, y, z, -x, -y or -z)");
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Camera>(m, "Camera", "A pinhole camera: pixel (0, 0) is the image's top-left corner.")
      .def(py::init([](Vec3 position, Vec3 look_at, Vec3 up, float fov, int width, int height) {
             return Camera{position, look_at, up, fov, width, height};
           }),
           py::kw_only(), py::arg("position") = Vec3(0, 0, 5), py::arg("look_at") = Vec3(0, 0, 0),
           py::arg("up") = Vec3(0, 1, 0), py::arg("fov") = 40.0f, py::arg("width") = 512,
           py::arg("height") = 512)
      .def_readwrite("position", &Camera::position)
      .def_readwrite("look_at", &Camera::look_at)
      .def_readwrite("up", &Camera::up)
      .def_readwrite("fov", &Camera::vertical_fov_degrees, "Vertical field of view, degrees.")
      .def_readwrite("width", &Camera::width)
      .def_readwrite("height", &Camera::height)
      .def("__repr__", [](const Camera& c) {
        return "<penumbra.Camera " + std::to_string(c.width) + "x" + std::to_string(c.height) + ">";
      });

  py::class_<Material>(m, "Material",
                       "A diffuse surface with an optional GGX specular lobe (glTF's "
                       "metallic-roughness model: roughness, metallic, specular = a "
                       "dielectric's F0, all in [0, 1]; specular and metallic 0: Lambertian) and "
                       "an optional perfect mirror (RGB reflectances in [0, 1], albedo + mirror "
                       "at most 1).")
      .def(py::init([](std::string name, Vec3 albedo, Vec3 mirror, float roughness, float metallic,
                       float specular, Vec3 emission) {
             Material mat;
             mat.name = std::move(name);
             mat.albedo = albedo;
             mat.mirror = mirror;
             mat.roughness = roughness;
             mat.metallic = metallic;
             mat.specular = specular;
             mat.emission = emission;
             return mat;
           }),
           py::kw_only(), py::arg("name") = "material", py::arg("albedo") = Vec3(0.8f, 0.8f, 0.8f),
           py::arg("mirror") = Vec3(0, 0, 0), py::arg("roughness") = 0.5f,
           py::arg("metallic") = 0.0f, py::arg("specular") = 0.0f,
           py::arg("emission") = Vec3(0, 0, 0))
      .def_readwrite("name", &Material::name)
      .def_readwrite("albedo", &Material::albedo)
      .def_readwrite("mirror", &Material::mirror)
      .def_readwrite("roughness", &Material::roughness)
      .def_readwrite("metallic", &Material::metallic)
      .def_readwrite("specular", &Material::specular)
      .def_readwrite("emission", &Material::emission)
      .def_property_readonly("has_albedo_map",
                             [](const Material& mat) { return bool(mat.albedo_map); })
      .def("__repr__",
           [](const Material& mat) { return "<penumbra.Material '" + mat.name + "'>"; });

  py::class_<RectLight>(m, "RectLight",
                        "A parallelogram area light corner + s edge_u + t edge_v, emitting "
                        "`radiance` towards cross(edge_u, edge_v).")
      .def(py::init([](Vec3 corner, Vec3 edge_u, Vec3 edge_v, Vec3 radiance) {
             return RectLight{corner, edge_u, edge_v, radiance};
           }),
           py::arg("corner"), py::arg("edge_u"), py::arg("edge_v"),
           py::arg("radiance") = Vec3(1, 1, 1))
      .def_readwrite("corner", &RectLight::corner)
      .def_readwrite("edge_u", &RectLight::edge_u)
      .def_readwrite("edge_v", &RectLight::edge_v)
      .def_readwrite("radiance", &RectLight::radiance)
      .def_readwrite("visible", &RectLight::visible)
      .def_property_readonly("area", &RectLight::area)
      .def_property_readonly("normal", &RectLight::normal)
      .def("__repr__", [](const RectLight&) { return std::string("<penumbra.RectLight>"); });
  py::class_<LinearLight>(m, "LinearLight",
                          "A segment a -> b of isotropic emitters, `intensity` per unit length.")
      .def(py::init([](Vec3 a, Vec3 b, Vec3 intensity) {
             return LinearLight{a, b, intensity};
           }),
           py::arg("a"), py::arg("b"), py::arg("intensity") = Vec3(1, 1, 1))
      .def_readwrite("a", &LinearLight::a)
      .def_readwrite("b", &LinearLight::b)
      .def_readwrite("intensity", &LinearLight::intensity)
      .def_property_readonly("length", &LinearLight::length)
      .def("__repr__", [](const LinearLight&) { return std::string("<penumbra.LinearLight>"); });
  py::class_<PolygonLight>(m, "PolygonLight",
                           "A planar convex polygon (3 to 16 vertices) emitting `radiance` to the "
                           "side its vertices wind counter-clockwise around.")
      .def(py::init([](std::vector<Vec3> vertices, Vec3 radiance) {
             return PolygonLight{std::move(vertices), radiance};
           }),
           py::arg("vertices"), py::arg("radiance") = Vec3(1, 1, 1))
      .def_readwrite("vertices", &PolygonLight::vertices)
      .def_readwrite("radiance", &PolygonLight::radiance)
      .def_readwrite("visible", &PolygonLight::visible)
      .def_property_readonly("area", &PolygonLight::area)
      .def_property_readonly("normal", &PolygonLight::normal)
      .def("__repr__", [](const PolygonLight&) { return std::string("<penumbra.PolygonLight>"); });

  py::class_<SceneMesh> scene_mesh(m, "SceneMesh",
                                   "A mesh of a scene, in world space, with its material (an "
                                   "index into the scene's materials).");
  scene_mesh
      .def(py::init([](const TriangleMesh& mesh, uint32_t material, std::string name) {
             return SceneMesh{std::move(name), mesh, material};
           }),
           py::arg("mesh"), py::arg("material") = 0, py::arg("name") = "mesh")
      .def_readwrite("name", &SceneMesh::name)
      .def_readwrite("material", &SceneMesh::material)
      .def_property(
          "mesh", [](const SceneMesh& s) { return TriangleMesh(s.mesh); },
          [](SceneMesh& s, const TriangleMesh& mesh) {
            retire_arrays(s.mesh);
            s.mesh = mesh;
          },
          "A copy of the mesh (its arrays are also this object's own, as views); assigning "
          "replaces it.")
      .def("__repr__", [](const SceneMesh& s) {
        return "<penumbra.SceneMesh '" + s.name + "': " + std::to_string(s.mesh.triangle_count()) +
               " triangles, material " + std::to_string(s.material) + ">";
      });
  def_mesh_arrays(scene_mesh);

  py::class_<PythonScene> scene(m, "Scene", R"(Everything a render needs: meshes in world space,
materials, lights, a camera, a sky. Edit it in place; render() checks it.)");
  scene.def(py::init<>())
      .def_readwrite("camera", &Scene::camera)
      .def_readwrite("background", &Scene::background,
                     "What rays that leave the scene see (unless background_is_sky).")
      .def_readwrite("background_is_sky", &Scene::background_is_sky)
      .def_readwrite("sky", &Scene::sky, "The sky's radiance from every unblocked direction.")
      .def_readwrite("exposure", &Scene::exposure, "The display exposure in stops it asks for.")
      .def_readonly("source", &Scene::source, "The file it was loaded from.")
      .def_readonly("files", &Scene::files, "Every file it was read from.")
      .def_readonly("warnings", &Scene::warnings, "What loading left out.")
      .def_readonly("load_seconds", &PythonScene::load_seconds)
      .def_property_readonly("triangle_count", &Scene::triangle_count)
      .def_property_readonly("bounds",
                             [](const Scene& s) {
                               const Bounds3 b = s.bounds();
                               return py::make_tuple(b.lo, b.hi);
                             })
      .def(
          "add_material", [](PythonScene& s, const Material& mat) { return s.add_material(mat); },
          py::arg("material"), "Adds a material; returns its index.")
      .def(
          "add_mesh",
          [](PythonScene& s, const TriangleMesh& mesh, uint32_t material, const std::string& name) {
            s.add_mesh(mesh, material, name);
            return s.meshes.size() - 1;
          },
          py::arg("mesh"), py::arg("material") = 0, py::arg("name") = "mesh",
          "Adds a copy of `mesh` (world space) with material index `material`; returns its index.")
      .def(
          "add_light", [](PythonScene& s, const Light& light) { s.add_light(light); },
          py::arg("light"), "Adds a RectLight, LinearLight or PolygonLight.")
      .def("add_emissive_lights", &Scene::add_emissive_lights,
           "Adds a triangle light for each triangle of each mesh whose material emits; returns "
           "how many (call it once the meshes are in).")
      .def("check", &Scene::check,
           "Raises InputError for what render() would refuse: a material index out of range, a "
           "bad light, arrays whose lengths disagree.");
  def_list<SceneMesh>(scene, "mesh", &Scene::meshes, [](SceneMesh& s) { retire_arrays(s.mesh); });
  def_list<Light>(scene, "light", &Scene::lights, [](Light&) {});
  def_list<Material>(scene, "material", &Scene::materials, [](Material&) {});

  m.def(
      "_load_scene",
      [](const std::string& path, const std::string& default_light, const std::string& light_from,
         const std::string& up, std::optional<std::pair<float, float>> orbit,
         std::optional<float> fov, std::optional<float> fit, std::optional<float> distance,
         std::optional<Vec3> sky, const std::string& sky_map, std::optional<float> smooth_angle,
         bool flat) {
        SceneLoadOptions o;
        if (default_light == "linear")
          o.default_light = DefaultLight::linear;
        else if (default_light != "rect")
          throw InputError("default_light='" + default_light + "': rect or linear");
        if (light_from == "fixed")
          o.light_from = LightFrom::fixed;
        else if (light_from != "camera")
          throw InputError("light_from='" + light_from + "': camera or fixed");
        o.up = up_named(up);
        if (orbit) {
          o.framing.azimuth_degrees = orbit->first;
          o.framing.elevation_degrees = orbit->second;
        }
        o.framing.vertical_fov_degrees = fov;
        o.framing.margin = fit;
        o.framing.distance = distance;
        o.sky = sky;
        o.sky_map = sky_map;
        o.smoothing.smooth_angle_degrees = smooth_angle;
        o.smoothing.flat = flat;
        py::gil_scoped_release unlocked;
        const Stopwatch clock;
        PythonScene scene;
        static_cast<Scene&>(scene) = load_scene(path, o);
        scene.load_seconds = clock.seconds();
        return scene;
      },
      py::arg("path"), py::arg("default_light"), py::arg("light_from"), py::arg("up"),
      py::arg("orbit"), py::arg("fov"), py::arg("fit"), py::arg("distance"), py::arg("sky"),
      py::arg("sky_map"), py::arg("smooth_angle"), py::arg("flat"));
}

}  // namespace penumbra::python
