// penumbra._render: a render on a thread of its own while the calling thread waits with the GIL
// released, waking every 50 ms to pass progress to the Python callback, to see Ctrl-C
// (PyErr_CheckSignals: Python's handler only flags a signal; the main thread must look) and to
// look at the cancel token. Either stops the render through RenderParams::cancel, which ends
// it within a tile.

#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "array_views.h"
#include "bindings.h"
#include "penumbra/error.h"
#include "penumbra/render.h"
#include "penumbra/render_report.h"
#include "penumbra/render_settings.h"
#include "python_scene.h"

namespace penumbra::python {
namespace {

// Parameters or settings as dicts of key, kind, range or choices, default and help.
py::list parameter_dicts(const std::vector<ParameterInfo>& rows) {
  py::list out;
  for (const ParameterInfo& p : rows) {
    py::dict d;
    d["key"] = p.key;
    static const char* kinds[] = {"integer", "real", "boolean", "choice"};
    d["kind"] = kinds[int(p.kind)];
    if (p.kind == ParameterKind::integer || p.kind == ParameterKind::real) {
      d["min"] = p.min;
      d["max"] = p.max;
    }
    if (p.kind == ParameterKind::choice) d["choices"] = p.choices;
    d["default"] = p.default_text;
    d["help"] = p.help;
    out.append(d);
  }
  return out;
}

// A flag any thread may raise to stop the renders it was given to.
struct CancelToken {
  std::atomic<bool> flag{false};
};

template <class T>
T value_of(const py::handle& v, const std::string& key, const char* kind) {
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
    throw InputError(key + "=" + py::repr(v).cast<std::string>() + ": not " + kind);
  }
}

ParameterValue parameter_value(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return value_of<int64_t>(v, key, "an integer");
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  // NumPy scalars and the like: by what they convert to.
  if (PyIndex_Check(v.ptr())) return value_of<int64_t>(v, key, "an integer");
  return value_of<double>(v, key, "a number, a boolean or a string");
}

// The render's own keys; every other keyword is an integrator parameter.
RenderParams render_params(const std::string& integrator, const py::dict& keywords) {
  RenderParams p;
  p.settings.type = integrator;
  p.settings.type_origin = "integrator=";
  for (const auto& [k, v] : keywords) {
    const std::string key = k.cast<std::string>();
    const std::string origin = key + "=";
    if (find_render_setting(key))
      set_render_setting(p, key, parameter_value(v, key), origin);
    else if (key == "seed")
      p.settings.seed = value_of<uint64_t>(v, key, "an integer >= 0");
    else if (key == "target_error" || key == "budget")
      p.settings.goal =
          QualityGoal{key == "budget" ? QualityGoal::Kind::budget : QualityGoal::Kind::target_error,
                      value_of<double>(v, key, "a number"), origin};
    else
      p.settings.set(key, parameter_value(v, key), "", origin);
  }
  // The render settings' ranges are their table's (penumbra/render_settings.h); the goal's and
  // the parameters' are render()'s to check: it throws InputError before any work.
  return p;
}

// A scene edited from Python may have meshes without normals (positions replaced, normals
// emptied): they are computed, as Scene::add_mesh does, once the indices are known to be good.
void complete_normals(PythonScene& scene) {
  for (SceneMesh& m : scene.meshes) {
    TriangleMesh& mesh = m.mesh;
    if (!mesh.normals.empty()) continue;
    for (const auto& t : mesh.triangles)
      for (uint32_t v : t)
        if (v >= mesh.positions.size()) return;  // Scene::check names it
    mesh.normals = compute_vertex_normals(mesh);
  }
}

py::tuple render_scene(PythonScene& scene, const std::string& integrator, const py::dict& keywords,
                       const py::object& progress, const py::object& status, CancelToken* token) {
  RenderParams params = render_params(integrator, keywords);
  complete_normals(scene);
  scene.check();

  std::atomic<bool> cancel{false};
  std::atomic<size_t> done{0}, total{0};
  std::mutex mutex;
  std::condition_variable woken;
  bool finished = false;
  std::vector<std::string> lines;  // the pilot's, for `status`
  std::optional<RenderResult> result;
  std::exception_ptr failure;
  params.cancel = &cancel;
  params.progress = [&](size_t d, size_t t) {
    total.store(t, std::memory_order_relaxed);
    done.store(d, std::memory_order_relaxed);
  };
  params.status = [&](const std::string& line) {
    const std::lock_guard<std::mutex> lock(mutex);
    lines.push_back(line);
  };

  std::thread worker([&] {
    try {
      result = render(scene, params);
    } catch (...) {
      failure = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(mutex);
    finished = true;
    woken.notify_all();
  });

  // Waits, calling back: a Python exception (Ctrl-C, or one the callback raised) cancels the
  // render and is raised once it has ended.
  std::optional<py::error_already_set> python_error;
  size_t told_done = size_t(-1), told_total = 0;
  for (;;) {
    std::vector<std::string> said;
    bool end = false;
    {
      py::gil_scoped_release unlocked;
      std::unique_lock<std::mutex> lock(mutex);
      woken.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished; });
      end = finished;
      said.swap(lines);
    }
    if (!python_error) {
      try {
        if (!status.is_none())
          for (const std::string& line : said) status(line);
        const size_t d = done.load(), t = total.load();
        if (!progress.is_none() && t > 0 && (d != told_done || t != told_total)) {
          progress(d, t);
          told_done = d;
          told_total = t;
        }
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      } catch (py::error_already_set& e) {
        python_error.emplace(std::move(e));
        cancel = true;
      }
      if (token && token->flag.load()) cancel = true;
    }
    if (end) break;
  }
  {
    py::gil_scoped_release unlocked;
    worker.join();
  }
  if (python_error) throw std::move(*python_error);
  if (failure) std::rethrow_exception(failure);

  RenderResult& r = *result;
  std::vector<std::string>& warnings = r.stats.warnings;
  warnings.insert(warnings.begin(), scene.warnings.begin(), scene.warnings.end());
  RunReport run;
  run.scene = scene.source;
  run.load_seconds = scene.load_seconds;
  run.load_parts = scene.load_times;
  const py::tuple image = array_of_image(r.image);
  return py::make_tuple(image[0], image[1], render_stats_json(r.stats, run));
}

}  // namespace

void bind_render(py::module_& m) {
  py::class_<CancelToken>(m, "CancelToken", R"(Stops the renders it is given to, from any thread:

    token = penumbra.CancelToken()
    threading.Timer(2.0, token.cancel).start()
    penumbra.render(scene, cancel=token)   # raises penumbra.CancelledError)")
      .def(py::init<>())
      .def(
          "cancel", [](CancelToken& t) { t.flag = true; }, "Stops them (thread-safe).")
      .def_property_readonly("cancelled", [](const CancelToken& t) { return t.flag.load(); })
      .def(
          "reset", [](CancelToken& t) { t.flag = false; }, "Lets the token be used again.");
  m.def("_render", &render_scene, py::arg("scene"), py::arg("integrator"), py::arg("keywords"),
        py::arg("progress"), py::arg("status"), py::arg("cancel"));
  m.def("integrator_names", &integrator_names,
        "The integrators by name, the default first: adaptive, brute, ratio, exact.");
  m.def(
      "integrator_parameters",
      [](const std::string& name) { return parameter_dicts(integrator_parameters(name)); },
      py::arg("integrator") = kDefaultIntegrator,
      "The integrator's parameters: dicts of key, kind, range or choices, default and help.");
  m.def(
      "render_settings", [] { return parameter_dicts(render_settings()); },
      "The render's own settings (width, pixel_samples, threads, ...), as integrator_parameters "
      "gives an integrator's: render() takes each as a keyword.");
}

}  // namespace penumbra::python
