// penumbra render: scene or mesh in, linear EXR (+ display PNG, + stats JSON) out.
// Three steps: parse the command line (integrator parameters come from the integrators' own
// tables), check what can be checked before rendering (the output paths, the OCIO config,
// display and view), then render and write the outputs as one set (penumbra/output_set.h). A bad
// option costs no render time, and a failed or cancelled run touches no file.

#include <tbb/parallel_invoke.h>
#include <boost/program_options.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <tuple>

#include "commands.h"
#include "distributed/same_inputs.h"
#include "distributed/world.h"
#include "options.h"
#include "penumbra/cancel.h"
#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/output_pattern.h"
#include "penumbra/output_set.h"
#include "penumbra/penumbra.h"
#include "penumbra/render_report.h"
#include "penumbra/stopwatch.h"
#include "progress.h"
#include "render_options.h"
#include "signals.h"

namespace penumbra::app {
namespace po = boost::program_options;

namespace {

// Where the output time went: the display transform, and encoding and writing each file.
struct OutputTimes {
  double transform = 0, exr = 0, png = 0;  // each part's own time
  double wall = 0;                         // all of them, side by side
};

// How the options say to load the scene (every rank loads it the same way).
SceneLoadOptions scene_load_options(const RenderOptions& o, const po::variables_map& vm) {
  SceneLoadOptions load_options;
  load_options.default_light = o.light == "linear" ? DefaultLight::linear : DefaultLight::rect;
  load_options.light_from = o.light_from == "fixed" ? LightFrom::fixed : LightFrom::camera;
  load_options.up = *up_axis_named(o.up);  // checked by parse_render_options
  if (vm.count("smooth-angle")) load_options.smoothing.smooth_angle_degrees = float(o.smooth_angle);
  load_options.smoothing.flat = o.flat;
  if (vm.count("roughness")) load_options.roughness = float(o.roughness);
  if (vm.count("metallic")) load_options.metallic = float(o.metallic);
  if (vm.count("specular")) load_options.specular = float(o.specular);
  FramingOptions& framing = load_options.framing;
  if (vm.count("orbit"))
    std::tie(framing.azimuth_degrees, framing.elevation_degrees) = *parse_orbit(o.orbit);
  if (vm.count("fov")) framing.vertical_fov_degrees = float(o.fov);
  if (vm.count("fit")) framing.margin = float(o.fit);
  if (vm.count("distance")) framing.distance = float(o.distance);
  if (vm.count("sky")) load_options.sky = *parse_sky(o.sky);
  if (vm.count("sky-map")) {
    load_options.sky_map = o.sky_map;
    if (!vm.count("sky")) load_options.sky = Vec3{1, 1, 1};
  }
  return load_options;
}

// The options of a batch's input: the same patterns, another input.
RenderOptions batch_options(const RenderOptions& o, const std::string& input) {
  RenderOptions oi = o;
  oi.input = input;
  oi.more_inputs.clear();
  return oi;
}

// The frames to render: --frames', or the one frame 0 (the scene's camera as it is).
std::vector<int> frames_of(const RenderOptions& o, const po::variables_map& vm) {
  return vm.count("frames") ? *parse_frames(o.frames) : std::vector<int>{0};
}
// The options of one frame of one input: each output's pattern expanded once (penumbra/
// output_pattern.h): {stem} is the input's, and with --frames the last run of # the frame's.
RenderOptions frame_options(const RenderOptions& o, const po::variables_map& vm, int frame) {
  RenderOptions of = o;
  std::optional<std::string> stem;
  const std::optional<int64_t> number =
      vm.count("frames") ? std::optional<int64_t>(frame) : std::nullopt;
  for (std::string* path : {&of.exr_path, &of.png_path, &of.stats_path}) {
    if (path->empty() || *path == "-") continue;
    if (!stem && pattern_has_stem(*path)) stem = output_stem(o.input);
    *path = expand_output_pattern(*path, stem, number);
  }
  return of;
}

// The scene as the options say to load it, with --turntable's camera path (every rank loads it
// the same way).
Scene load_render_scene(const RenderOptions& o, const po::variables_map& vm) {
  Scene scene = load_scene(o.input, scene_load_options(o, vm));
  if (vm.count("turntable"))
    scene.turntable = Turntable{o.turntable, scene.camera.up, scene.camera.look_at};
  return scene;
}

// A failure already said on stderr (rank 0's report of another rank's): the command just ends.
struct AlreadyReported : std::runtime_error {
  AlreadyReported() : std::runtime_error("already reported") {}
};

// Loads the scene on every rank of a distributed render and has the ranks agree on what they
// loaded (distributed/same_inputs.h): the first rank that failed, or read other contents, is
// named by rank 0, and every rank ends before rendering. Returns the scene when all agree.
Scene load_on_every_rank(const RenderOptions& o, const po::variables_map& vm, World& world) {
  std::optional<Scene> scene;
  std::string error;
  try {
    scene = load_render_scene(o, vm);
  } catch (const CancelledError&) {
    throw;
  } catch (const std::exception& e) {
    error = e.what();
  }
  const std::string problem =
      load_disagreement(world.gather_all(load_report(scene ? &*scene : nullptr, error)));
  if (problem.empty()) return std::move(*scene);
  if (world.rank() == 0) std::fprintf(stderr, "penumbra render: %s\n", problem.c_str());
  world.barrier();  // the message is out before any rank ends (mpirun then ends the job)
  throw AlreadyReported();
}

// A rank other than 0 of a distributed render: load, render the tiles it is given, send them;
// rank 0 writes. An error ends the whole job, naming the rank.
int render_as_rank(const RenderOptions& o, const po::variables_map& vm, const RenderParams& params,
                   World& world) {
  try {
    Scene scene = load_on_every_rank(o, vm, world);
    const Camera still = scene.camera;
    for (int frame : frames_of(o, vm)) {  // as rank 0 does, frame by frame
      scene.camera = still;
      scene.camera = scene.camera_at(frame);
      world.render(scene, params, nullptr);
    }
    return kOk;
  } catch (const AlreadyReported&) {
    return kFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra render: rank %d: %s\n", world.rank(), e.what());
    return world.abort(dynamic_cast<const CancelledError*>(&e) ? kCancelled : kFailure);
  }
}

// The render parameters the options give (values are checked when the render starts).
RenderParams render_params(const RenderOptions& o, const po::variables_map& vm) {
  RenderParams params;
  IntegratorSettings& set = params.settings;
  if (vm.count("integrator")) set.type = o.integrator, set.type_origin = "--integrator";
  if (vm.count("seed")) set.seed = std::stoull(o.seed);  // checked by parse_render_options
  if (vm.count("target-error"))
    set.goal = QualityGoal{QualityGoal::Kind::target_error, o.target_error, "--target-error"};
  if (vm.count("budget")) set.goal = QualityGoal{QualityGoal::Kind::budget, o.budget, "--budget"};
  for (const auto& [key, option] : o.parameters)
    if (vm.count(option.flag)) set.set(key, option.text, "", "--" + option.flag);
  apply_render_settings(o, vm, params);  // checked by parse_render_options
  params.cancel = &cancel_flag();
  return params;
}

// Every output, checked before any work: a path that cannot be written fails now, not after the
// render, and no output may replace an input. `owner`: the batch input they belong to.
void add_outputs(const RenderOptions& o, OutputSet& outputs, const std::string& owner = "") {
  outputs.add_input(o.input);
  if (!o.exr_path.empty()) outputs.add(o.exr_path, OutputSet::no_stdout, owner);
  if (!o.png_path.empty()) outputs.add(o.png_path, OutputSet::allow_stdout, owner);
  if (!o.stats_path.empty()) outputs.add(o.stats_path, OutputSet::allow_stdout, owner);
}

// Every output of the run, of every input and every frame, checked against each other and
// against every input of the run before any work: a batch whose outputs would replace one
// another, or an input of another item, fails whole, now.
void check_run_outputs(const RenderOptions& o, const po::variables_map& vm,
                       const std::vector<std::string>& items,
                       const std::vector<std::string>& run_inputs) {
  OutputSet plan;
  for (const std::string& input : run_inputs) plan.add_input(input);
  std::vector<int> frames = frames_of(o, vm);
  // A sequence of a million frames would hold millions of paths here: beyond the first
  // kPlannedFrames, each frame's outputs are checked when it starts (its own set).
  constexpr size_t kPlannedFrames = 10000;
  if (frames.size() > kPlannedFrames) frames.resize(kPlannedFrames);
  for (const std::string& item : items) {
    const RenderOptions oi = batch_options(o, item);
    for (int frame : frames)
      add_outputs(frame_options(oi, vm, frame), plan, items.size() > 1 ? item : "");
  }
}

// Encodes the EXR and the PNG and writes them to their temporaries, at the same time (each is
// compressed on its own: the PNG by zlib on one thread, the EXR by OpenEXR's pool); returns
// what each part took.
OutputTimes write_images(const RenderOptions& o, const Image& image, const std::string& integrator,
                         const std::optional<color::OutputTransform>& display, OutputSet& outputs) {
  OutputTimes times;
  auto write_exr = [&] {
    if (o.exr_path.empty()) return;  // -o OUT.png: the display image alone
    const Stopwatch clock;
    color::ExrMetadata meta;
    meta.strings["software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
    meta.strings["penumbra:integrator"] = integrator;
    meta.strings["penumbra:colorspace"] = "Linear Rec.709 (sRGB)";
    meta.compression = *color::exr_compression_named(o.exr_compression);
    outputs.write(
        o.exr_path,
        color::encode_exr(image, o.half ? color::ExrPixelType::half : color::ExrPixelType::float32,
                          meta));
    times.exr = clock.seconds();
  };
  auto write_png = [&] {
    if (!display) return;
    Stopwatch clock;
    const color::DisplayFormat format = display_image_format(o);
    const bool keep_alpha = o.alpha == "keep";
    // An HDR holds the light as rendered; the others the view's display-encoded pixels.
    const color::DisplayPixels pixels = color::is_scene_linear(format)
                                            ? color::display_pixels_of(image, keep_alpha)
                                            : display->to_display(image, keep_alpha);
    times.transform = clock.seconds();
    clock.restart();
    color::DisplayImageOptions options;
    options.srgb = display->display() == "sRGB" && !color::is_scene_linear(format);
    options.bit_depth = o.bit_depth;
    options.dither = o.dither == "on";
    options.text["Software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
    if (!color::is_scene_linear(format)) {
      options.text["penumbra:display"] = display->display();
      options.text["penumbra:view"] = display->view();
      options.text["penumbra:transform"] = display->description();
    }
    outputs.write(o.png_path, color::encode_display_image(format, pixels, options));
    times.png = clock.seconds();
  };
  const Stopwatch wall;
  tbb::parallel_invoke(write_exr, write_png);
  times.wall = wall.seconds();
  return times;
}

// What a render's warnings are: the scene's and the options' without effect first; the image
// gathered from other ranks checked; a --half EXR's clamped values; each said unless --quiet.
const std::vector<std::string>& finish_warnings(const RenderOptions& o, const po::variables_map& vm,
                                                const Scene& scene, const World* world,
                                                RenderResult& result) {
  std::vector<std::string>& warnings = result.stats.warnings;
  warnings.insert(warnings.begin(), scene.warnings.begin(), scene.warnings.end());
  const std::vector<std::string> unused = options_without_effect(o, vm, scene);
  warnings.insert(warnings.begin(), unused.begin(), unused.end());
  // render() checked its own tiles; the image gathered from the other ranks is checked too.
  if (world)
    require_finite_image(result.image,
                         scene.files.empty() ? std::string("the scene") : scene.files.front());
  // Half floats end at 65504: larger values are clamped, and said, rather than made infinite.
  if (o.half)
    if (const size_t clamped = color::clamp_for_half(result.image))
      warnings.push_back(std::to_string(clamped) +
                         " values beyond half's range clamped to +-65504 in the --half EXR "
                         "(drop --half to keep them)");
  for (const std::string& w : warnings)
    if (!o.quiet) std::fprintf(stderr, "penumbra render: warning: %s\n", w.c_str());
  return warnings;
}

// The render's summary line on stderr, and the quality pilot's.
void print_summary(const RenderStats& s) {
  std::fprintf(stderr, "%dx%d, %s, %.2f visibility tests/pixel, render %.2fs on %d threads\n",
               s.width, s.height, s.integrator.c_str(),
               double(s.visibility_tests) / (double(s.width) * s.height), s.render_seconds,
               s.threads);
  if (const std::optional<QualityPilotStats>& p = s.pilot) {
    const double pixels = double(s.width) * s.height;
    if (p->goal == "budget") {
      std::string waves;
      for (const QualityPilotStats::Wave& w : p->waves)
        waves += (waves.empty() ? "" : ", ") + text_number(w.value);
      std::fprintf(stderr,
                   "budget %g tests/pixel: %s %g, in %zu wave%s at %s; the pilot %.2f "
                   "tests/pixel more (%zu tiles, %zu trials, %.2fs)\n",
                   p->goal_value, p->parameter.c_str(), p->value, p->waves.size(),
                   p->waves.size() == 1 ? "" : "s", waves.c_str(),
                   double(p->visibility_tests) / pixels, p->tiles, p->trials.size(), p->seconds);
    } else
      std::fprintf(stderr,
                   "target error %g: %s %g, pilot's estimate %s; the pilot %.2f "
                   "tests/pixel (%zu tiles, %zu trials, %.2fs)\n",
                   p->goal_value, p->parameter.c_str(), p->value,
                   p->predicted < 0 ? "none (an untried value)" : text_number(p->predicted).c_str(),
                   double(p->visibility_tests) / pixels, p->tiles, p->trials.size(), p->seconds);
  }
}

// Renders one input (every frame of it) and writes its outputs; throws on failure. `world`:
// the ranks sharing its tiles, or none (a batch's input, rendered here alone).
void render_input(const RenderOptions& o, const po::variables_map& vm, RenderParams params,
                  World* world, const std::vector<std::string>& run_inputs) {
  // The display transform first (the outputs were checked by check_run_outputs): a bad config,
  // display or view fails before any work.
  std::optional<color::OutputTransform> display;
  color::OutputTransformParams display_params;
  if (!o.png_path.empty()) {
    display_params.config = o.config;
    display_params.display = o.display;
    display_params.view = o.view;
    display_params.looks = o.looks;
    display_params.exposure = o.exposure;
    display.emplace(display_params);
  }

  Stopwatch load;
  Scene scene = world ? load_on_every_rank(o, vm, *world) : load_render_scene(o, vm);
  // The scene's own exposure (the bare-mesh rig's), unless --exposure says otherwise: the
  // display is built again, which costs milliseconds.
  if (display && !vm.count("exposure") && scene.exposure != 0) {
    color::OutputTransformParams exposed = display_params;
    exposed.exposure = scene.exposure;
    display.emplace(exposed);
  }
  const double load_seconds = load.seconds();

  // One frame, or each of --frames: its camera on the scene's path, its outputs a set of
  // their own (a failure leaves the frames before it complete).
  const Camera still = scene.camera;
  for (int frame : frames_of(o, vm)) {
    const RenderOptions of = frame_options(o, vm, frame);
    scene.camera = still;
    scene.camera = scene.camera_at(frame);
    OutputSet outputs;
    for (const std::string& file : run_inputs) outputs.add_input(file);
    for (const std::string& file : scene.files) outputs.add_input(file);
    add_outputs(of, outputs);

    ProgressBar bar(vm.count("frames") ? "frame " + std::to_string(frame) : "rendering",
                    progress_style(o.quiet));
    params.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
    // The pilot's trials, once (every rank runs the same pilot).
    if (!o.quiet && (!world || world->rank() == 0))
      params.status = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    std::vector<RankStats> ranks;
    RenderResult result = world ? world->render(scene, params, &ranks) : render(scene, params);
    bar.finish();
    const std::vector<std::string>& warnings = finish_warnings(o, vm, scene, world, result);
    // --strict: a warning fails the run, before any output is written.
    if (o.strict && !warnings.empty())
      throw Error("--strict: " + std::to_string(warnings.size()) +
                  " warning(s), the first: " + warnings.front());

    const OutputTimes output_times =
        write_images(of, result.image, result.stats.integrator, display, outputs);
    if (!of.stats_path.empty()) {
      RunReport run;
      run.scene = o.input;
      run.load_seconds = load_seconds;
      run.load_parts = scene.load_times;
      run.output_seconds = output_times.wall;
      run.display_transform_seconds = output_times.transform;
      run.exr_seconds = output_times.exr;
      run.display_image_seconds = output_times.png;
      run.ranks = ranks;
      outputs.write(of.stats_path, render_stats_json(result.stats, run));
    }
    outputs.commit();
    // "wrote" goes to stdout, unless stdout is one of the outputs; --quiet drops it.
    FILE* report = outputs.writes_stdout() ? stderr : stdout;
    for (const std::string* path : {&of.exr_path, &of.png_path, &of.stats_path})
      if (!o.quiet && !path->empty() && *path != "-")
        std::fprintf(report, "wrote %s\n", path->c_str());
    if (!o.quiet) print_summary(result.stats);
  }
}

}  // namespace

int render_command(const std::vector<std::string>& args) {
  RenderOptions o;
  po::variables_map vm;
  if (auto exit = parse_render_options(args, o, vm)) return *exit;
  RenderParams params = render_params(o, vm);
  try {
    check_settings(params.settings);  // the values given as options; the scene's come later
  } catch (const InputError& e) {
    return usage_error("render", e.what());
  }
  std::optional<World> joined;
  try {
    joined.emplace();  // under mpirun: this process's rank
  } catch (const std::exception& e) {
    return command_failed("render", e);
  }
  World& world = *joined;
  std::vector<std::string> items{o.input};
  items.insert(items.end(), o.more_inputs.begin(), o.more_inputs.end());
  // Every file the run reads: its inputs, the OCIO config and the LUTs it names (a FIFO among
  // them is refused here: OCIO would block on it), the sky map. No output may replace one.
  std::vector<std::string> run_inputs = items;
  // Every output of every input and frame, before any work. Every rank checks, only rank 0
  // says what is wrong, and the ranks end together when any failed (a rank that went on alone
  // would wait for the others forever).
  int plan_failed = 0;
  try {
    if (!o.png_path.empty()) {
      for (const std::string& file : color::config_files(o.config)) run_inputs.push_back(file);
    } else if (!o.config.empty()) {
      run_inputs.push_back(o.config);  // not read without --png, but still not an output
    }
    if (vm.count("sky-map")) run_inputs.push_back(o.sky_map);
    check_run_outputs(o, vm, items, run_inputs);
  } catch (const std::exception& e) {
    plan_failed = world.rank() == 0 ? command_failed("render", e) : kFailure;
  }
  if (world.sum(plan_failed ? 1 : 0) > 0)
    return world.rank() == 0 && plan_failed ? plan_failed : kFailure;
  // A batch: the inputs are the work items (across ranks, every size-th one here), each
  // rendered by one process; a failing input is said by name and the others go on. A cancel
  // ends the batch: the inputs done are kept, "cancelled" is said once, and the exit is 130.
  if (!o.more_inputs.empty()) {
    int failed = 0;
    for (size_t i = size_t(world.rank()); i < items.size(); i += size_t(world.size())) {
      try {
        render_input(batch_options(o, items[i]), vm, params, nullptr, run_inputs);
      } catch (const std::exception& e) {
        if (cancel_requested() || dynamic_cast<const CancelledError*>(&e)) break;
        command_failed("render", e);
        ++failed;
      }
    }
    if (cancel_requested()) {
      std::fprintf(stderr, "\npenumbra render: cancelled; the inputs rendered before are kept\n");
      return world.abort(kCancelled);
    }
    // Only rank 0 says how it went, once all are done: mpirun ends the whole job as soon as one
    // process exits non-zero, which would cut the others' inputs short.
    const int failures = world.sum(failed);
    if (world.rank() != 0) return kOk;
    if (failures)
      std::fprintf(stderr, "penumbra render: %d of %zu inputs failed\n", failures, items.size());
    return failures ? kFailure : kOk;
  }
  if (world.rank() != 0) return render_as_rank(o, vm, params, world);
  try {
    render_input(o, vm, params, world.distributed() ? &world : nullptr, run_inputs);
    return kOk;
  } catch (const AlreadyReported&) {
    return kFailure;
  } catch (const std::exception& e) {
    // Distributed: the other ranks wait on this one; end the job (mpirun exits non-zero).
    return world.abort(command_failed("render", e));
  }
}

}  // namespace penumbra::app
