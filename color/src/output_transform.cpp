// The OCIO output stage. Config errors and unknown names are reported with the config's path and
// the names that do exist, so a user can fix the command line without opening the config.

#include "penumbra/color/output_transform.h"

#include <OpenColorIO/OpenColorIO.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/text.h"

namespace penumbra::color {
namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

namespace {

std::string executable_dir() {
  char buf[PATH_MAX];
  ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return {};
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

}  // namespace

std::string bundled_config_path() {
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("PENUMBRA_DATA_DIR"); dir && *dir)
    candidates.push_back(fs::path(dir) / "ocio/config.ocio");
  std::string exe = executable_dir();
  if (!exe.empty()) candidates.push_back(fs::path(exe) / "../share/penumbra/ocio/config.ocio");
  candidates.push_back(fs::path(PENUMBRA_INSTALL_DATA_DIR) / "ocio/config.ocio");
  candidates.push_back(fs::path(PENUMBRA_SOURCE_DATA_DIR) / "ocio/config.ocio");
  std::error_code ec;
  for (const fs::path& p : candidates)
    if (fs::is_regular_file(p, ec)) return fs::weakly_canonical(p, ec).string();
  throw Error("cannot find Penumbra's bundled OCIO config (set PENUMBRA_DATA_DIR or --config)");
}

std::string resolve_config_path(const std::string& explicit_config) {
  if (!explicit_config.empty()) return explicit_config;
  if (const char* env = std::getenv("OCIO"); env && *env) return env;
  return bundled_config_path();
}

namespace {

// The files a transform reads (FileTransforms, in groups too), resolved on the config's search
// path without opening them; a name that does not resolve is left to OCIO to report when used.
void add_transform_files(const OCIO::ConstConfigRcPtr& config, const OCIO::ConstTransformRcPtr& t,
                         std::vector<std::string>& files) {
  if (!t) return;
  if (auto group = OCIO::DynamicPtrCast<const OCIO::GroupTransform>(t)) {
    for (int i = 0; i < group->getNumTransforms(); ++i)
      add_transform_files(config, group->getTransform(i), files);
  } else if (auto file = OCIO::DynamicPtrCast<const OCIO::FileTransform>(t)) {
    try {
      const std::string found = config->getCurrentContext()->resolveFileLocation(file->getSrc());
      if (std::find(files.begin(), files.end(), found) == files.end()) files.push_back(found);
    } catch (const OCIO::Exception&) {
    }
  }
}

// Every file the config's transforms may read: colour spaces, looks, view and named transforms.
std::vector<std::string> transform_files(const OCIO::ConstConfigRcPtr& config) {
  std::vector<std::string> files;
  auto add = [&](const OCIO::ConstTransformRcPtr& t) { add_transform_files(config, t, files); };
  const int spaces =
      config->getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL);
  for (int i = 0; i < spaces; ++i) {
    const char* name =
        config->getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL, i);
    if (OCIO::ConstColorSpaceRcPtr cs = config->getColorSpace(name)) {
      add(cs->getTransform(OCIO::COLORSPACE_DIR_TO_REFERENCE));
      add(cs->getTransform(OCIO::COLORSPACE_DIR_FROM_REFERENCE));
    }
  }
  for (int i = 0; i < config->getNumLooks(); ++i)
    if (OCIO::ConstLookRcPtr look = config->getLook(config->getLookNameByIndex(i))) {
      add(look->getTransform());
      add(look->getInverseTransform());
    }
  for (int i = 0; i < config->getNumViewTransforms(); ++i)
    if (auto vt = config->getViewTransform(config->getViewTransformNameByIndex(i))) {
      add(vt->getTransform(OCIO::VIEWTRANSFORM_DIR_TO_REFERENCE));
      add(vt->getTransform(OCIO::VIEWTRANSFORM_DIR_FROM_REFERENCE));
    }
  for (int i = 0; i < config->getNumNamedTransforms(OCIO::NAMEDTRANSFORM_ALL); ++i)
    if (auto nt = config->getNamedTransform(
            config->getNamedTransformNameByIndex(OCIO::NAMEDTRANSFORM_ALL, i))) {
      add(nt->getTransform(OCIO::TRANSFORM_DIR_FORWARD));
      add(nt->getTransform(OCIO::TRANSFORM_DIR_INVERSE));
    }
  return files;
}

// The config, checked; every file its transforms read must be a regular file (OCIO would block
// opening a FIFO, and ignores signals while it does).
OCIO::ConstConfigRcPtr open_config(const std::string& path,
                                   std::vector<std::string>* files = nullptr) {
  if (path.rfind("ocio://", 0) != 0) require_regular_input(path);  // a FIFO would block OCIO
  OCIO::ConstConfigRcPtr config;
  try {
    config = OCIO::Config::CreateFromFile(path.c_str());
    config->validate();
  } catch (const OCIO::Exception& e) {
    throw InputError(path, "", std::string("invalid OCIO config: ") + e.what());
  }
  std::vector<std::string> read = transform_files(config);
  for (const std::string& file : read) {
    std::error_code ec;
    if (fs::exists(fs::status(file, ec))) require_regular_input(file);
  }
  if (files) *files = std::move(read);
  return config;
}

std::vector<std::string> color_space_names(const OCIO::ConstConfigRcPtr& config) {
  std::vector<std::string> spaces;
  for (int i = 0; i < config->getNumColorSpaces(); ++i)
    spaces.push_back(config->getColorSpaceNameByIndex(i));
  return spaces;
}

void require_color_space(const OCIO::ConstConfigRcPtr& config, const std::string& path,
                         const std::string& name) {
  if (!config->getColorSpace(name.c_str()))
    throw InputError(
        path, "",
        "unknown colour space '" + name + "' (choices: " + join(color_space_names(config)) + ")");
}

}  // namespace

ConfigSummary describe_config(const std::string& config_arg) {
  ConfigSummary out;
  out.path = resolve_config_path(config_arg);
  OCIO::ConstConfigRcPtr config = open_config(out.path);
  out.default_display = config->getDefaultDisplay();
  for (int i = 0; i < config->getNumDisplays(); ++i) {
    ConfigSummary::Display d;
    d.name = config->getDisplay(i);
    for (int v = 0; v < config->getNumViews(d.name.c_str()); ++v)
      d.views.push_back(config->getView(d.name.c_str(), v));
    d.default_view = config->getDefaultView(d.name.c_str());
    out.displays.push_back(d);
  }
  for (int i = 0; i < config->getNumColorSpaces(); ++i) {
    OCIO::ConstColorSpaceRcPtr cs = config->getColorSpace(config->getColorSpaceNameByIndex(i));
    out.color_spaces.push_back({cs->getName(), cs->getFamily(), cs->getEncoding(), cs->isData()});
  }
  for (int i = 0; i < config->getNumRoles(); ++i)
    out.roles.emplace_back(config->getRoleName(i), config->getRoleColorSpace(i));
  for (int i = 0; i < config->getNumLooks(); ++i) {
    OCIO::ConstLookRcPtr look = config->getLook(config->getLookNameByIndex(i));
    out.looks.push_back({look->getName(), look->getProcessSpace()});
  }
  return out;
}

std::string color_space_for_file(const std::string& config_arg, const std::string& image_path) {
  const std::string path = resolve_config_path(config_arg);
  OCIO::ConstConfigRcPtr config = open_config(path);
  // Rules may name a role ("default"): report the colour space it stands for.
  auto by_rules = [&] {
    const char* name = config->getColorSpaceFromFilepath(image_path.c_str());
    OCIO::ConstColorSpaceRcPtr cs = config->getColorSpace(name);
    return std::string(cs ? cs->getName() : name);
  };
  if (!config->filepathOnlyMatchesDefaultRule(image_path.c_str())) return by_rules();
  const std::string ext = "." + file_extension(image_path);
  if (ext == ".png") {
    // No rule says: an 8-bit image is display-referred sRGB. Find the config's texture space.
    const char* preferred[] = {"srgb - texture", "srgb_texture", "utility - srgb - texture",
                               "srgb_tx", "srgb"};
    for (const char* want : preferred)
      for (const std::string& name : color_space_names(config))
        if (to_lower(name) == want) return name;
    for (const std::string& name : color_space_names(config))
      if (to_lower(name).find("srgb") != std::string::npos &&
          to_lower(name).find("linear") == std::string::npos)
        return name;
  }
  return by_rules();
}

namespace {

// The xy chromaticities of red, green, blue and white of a linear colour space, through a
// processor to an XYZ space; empty when the space is not linear.
std::vector<float> chromaticities_via(const OCIO::ConstConfigRcPtr& config, const char* space,
                                      const char* target, const float to_xyz[9]) {
  OCIO::ConstCPUProcessorRcPtr cpu;
  try {
    cpu = config->getProcessor(space, target)->getDefaultCPUProcessor();
  } catch (const OCIO::Exception&) {
    return {};
  }
  // Primaries, white, and a scaled white to check linearity.
  float rgb[5][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {0.25f, 0.25f, 0.25f}};
  for (auto& p : rgb) {
    cpu->applyRGB(p);
    if (to_xyz) {
      const float x = p[0], y = p[1], z = p[2];
      for (int r = 0; r < 3; ++r)
        p[r] = to_xyz[3 * r] * x + to_xyz[3 * r + 1] * y + to_xyz[3 * r + 2] * z;
    }
  }
  for (int c = 0; c < 3; ++c) {
    const float white = rgb[3][c], quarter = rgb[4][c];
    const float sum = rgb[0][c] + rgb[1][c] + rgb[2][c];
    if (std::fabs(quarter * 4 - white) > 1e-4f * std::max(1.0f, std::fabs(white)) ||
        std::fabs(sum - white) > 1e-4f * std::max(1.0f, std::fabs(white)))
      return {};  // not linear: no primaries describe it
  }
  std::vector<float> xy;
  for (int k = 0; k < 4; ++k) {
    const float X = rgb[k][0], Y = rgb[k][1], Z = rgb[k][2], sum = X + Y + Z;
    if (!(std::fabs(sum) > 1e-8f)) return {};
    xy.push_back(X / sum);
    xy.push_back(Y / sum);
  }
  return xy;
}

bool primaries_match(const std::vector<float>& xy, const float (&want)[6]) {
  for (int i = 0; i < 6; ++i)
    if (std::fabs(xy[size_t(i)] - want[i]) > 2e-3f) return false;
  return true;
}

}  // namespace

std::vector<float> color_space_chromaticities(const std::string& config_arg,
                                              const std::string& space) {
  const std::string path = resolve_config_path(config_arg);
  OCIO::ConstConfigRcPtr config = open_config(path);
  require_color_space(config, path, space);
  // ACES spaces are defined with the ACES white (0.32168, 0.33767): measured through the D65
  // interchange they would come out adapted to D65. So a space is first measured against the
  // aces_interchange space (ACES2065-1, whose own primaries and white are fixed by SMPTE ST
  // 2065-1); when its primaries are AP0's or AP1's, that measure is its own.
  if (config->hasRole("aces_interchange")) {
    // ACES2065-1 (AP0, ACES white) to XYZ.
    static const float ap0_to_xyz[9] = {0.9525523959f, 0.0f,          0.0000936786f,
                                        0.3439664498f, 0.7281660966f, -0.0721325464f,
                                        0.0f,          0.0f,          1.0088251844f};
    static const float ap0[6] = {0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f};
    static const float ap1[6] = {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f};
    const char* aces = config->getColorSpace("aces_interchange")
                           ? config->getColorSpace("aces_interchange")->getName()
                           : nullptr;
    if (aces) {
      const std::vector<float> xy = chromaticities_via(config, space.c_str(), aces, ap0_to_xyz);
      if (xy.size() == 8 && (primaries_match(xy, ap0) || primaries_match(xy, ap1))) return xy;
    }
  }
  if (!config->hasRole("cie_xyz_d65_interchange")) return {};
  OCIO::ConstColorSpaceRcPtr xyz_space = config->getColorSpace("cie_xyz_d65_interchange");
  if (!xyz_space) return {};
  return chromaticities_via(config, space.c_str(), xyz_space->getName(), nullptr);
}

std::string color_space_of_exr(const std::string& config_arg, const ExrFileInfo& info,
                               std::string* why) {
  const std::string path = resolve_config_path(config_arg);
  OCIO::ConstConfigRcPtr config = open_config(path);
  const auto tagged = info.strings.find("penumbra:colorspace");
  if (tagged != info.strings.end() && config->getColorSpace(tagged->second.c_str())) {
    if (why) *why = "its penumbra:colorspace attribute";
    return config->getColorSpace(tagged->second.c_str())->getName();
  }
  if (info.chromaticities.size() == 8)
    for (const std::string& name : color_space_names(config)) {
      const std::vector<float> xy = color_space_chromaticities(path, name);
      bool same = xy.size() == 8;
      for (size_t i = 0; same && i < 8; ++i)
        same = std::fabs(xy[i] - info.chromaticities[i]) < 1e-3f;
      if (same) {
        if (why) *why = "its chromaticities";
        return name;
      }
    }
  return {};
}

bool is_valid_exposure(double stops) {
  return std::isfinite(stops) && std::fabs(stops) <= 64;
}

namespace {

// A scale of 2^stops on every channel, in whatever space it is applied in.
OCIO::TransformRcPtr exposure_transform(double stops) {
  const double k = std::exp2(stops);
  const double m44[16] = {k, 0, 0, 0, 0, k, 0, 0, 0, 0, k, 0, 0, 0, 0, 1};
  auto t = OCIO::MatrixTransform::Create();
  t->setMatrix(m44);
  return t;
}

// What a transform is made of: the names it was built from and OCIO's processor.
struct TransformState {
  std::string config_path, input_space, display, view, output_space;
  std::vector<std::string> files;  // the config and the files its transforms read
  std::vector<std::string> looks;
  bool inverse = false;
  double exposure = 0;
  OCIO::ConstCPUProcessorRcPtr cpu;
};

}  // namespace

struct OutputTransform::Impl : TransformState {};

namespace {

// From the input space (through scene-linear, scaled, with an exposure) to an output colour
// space, through the looks when there are any.
OCIO::ConstCPUProcessorRcPtr colour_space_processor(const OCIO::ConstConfigRcPtr& config,
                                                    const TransformState& m,
                                                    const OutputTransformParams& params,
                                                    OCIO::TransformDirection direction) {
  try {
    // With an exposure: to scene-linear, scaled there, then on to the target.
    const std::string from = params.exposure != 0 ? OCIO::ROLE_SCENE_LINEAR : m.input_space;
    OCIO::TransformRcPtr to_target;
    if (params.looks.empty()) {
      auto t = OCIO::ColorSpaceTransform::Create();
      t->setSrc(from.c_str());
      t->setDst(m.output_space.c_str());
      to_target = t;
    } else {
      auto t = OCIO::LookTransform::Create();
      t->setSrc(from.c_str());
      t->setDst(m.output_space.c_str());
      t->setLooks(join(params.looks).c_str());
      to_target = t;
    }
    OCIO::ConstProcessorRcPtr processor;
    if (params.exposure == 0) {
      processor = config->getProcessor(to_target, direction);
    } else {
      auto to_linear = OCIO::ColorSpaceTransform::Create();
      to_linear->setSrc(m.input_space.c_str());
      to_linear->setDst(OCIO::ROLE_SCENE_LINEAR);
      auto group = OCIO::GroupTransform::Create();
      group->appendTransform(to_linear);
      group->appendTransform(exposure_transform(params.exposure));
      group->appendTransform(to_target);
      processor = config->getProcessor(group, direction);
    }
    return processor->getDefaultCPUProcessor();
  } catch (const OCIO::Exception& e) {
    throw InputError(m.config_path, "",
                     std::string("cannot build the colour space transform: ") + e.what());
  }
}

// The display and view asked for, or the config's defaults; each checked against its choices.
void choose_display_and_view(const OCIO::ConstConfigRcPtr& config,
                             const OutputTransformParams& params, TransformState& m) {
  std::vector<std::string> displays;
  for (int i = 0; i < config->getNumDisplays(); ++i) displays.push_back(config->getDisplay(i));
  m.display = params.display.empty() ? config->getDefaultDisplay() : params.display;
  if (std::find(displays.begin(), displays.end(), m.display) == displays.end())
    throw InputError(m.config_path, "",
                     "unknown display '" + m.display + "' (choices: " + join(displays) + ")");

  std::vector<std::string> views;
  for (int i = 0; i < config->getNumViews(m.display.c_str()); ++i)
    views.push_back(config->getView(m.display.c_str(), i));
  m.view = params.view.empty() ? config->getDefaultView(m.display.c_str()) : params.view;
  if (std::find(views.begin(), views.end(), m.view) == views.end())
    throw InputError(m.config_path, "",
                     "unknown view '" + m.view + "' for display '" + m.display +
                         "' (choices: " + join(views) + ")");
}

// From the input space to the display's view, through OCIO's viewing pipeline when there are
// looks or an exposure.
template <class Impl>
OCIO::ConstCPUProcessorRcPtr display_processor(const OCIO::ConstConfigRcPtr& config, const Impl& m,
                                               const OutputTransformParams& params,
                                               OCIO::TransformDirection direction) {
  try {
    auto dvt = OCIO::DisplayViewTransform::Create();
    dvt->setSrc(m.input_space.c_str());
    dvt->setDisplay(m.display.c_str());
    dvt->setView(m.view.c_str());
    OCIO::ConstProcessorRcPtr processor;
    if (params.looks.empty() && params.exposure == 0) {
      processor = config->getProcessor(dvt, direction);
    } else {
      // OCIO's viewing pipeline: looks, and the exposure as its scene-linear correction.
      auto pipeline = OCIO::LegacyViewingPipeline::Create();
      pipeline->setDisplayViewTransform(dvt);
      if (!params.looks.empty()) {
        pipeline->setLooksOverrideEnabled(true);
        pipeline->setLooksOverride(join(params.looks).c_str());
      }
      if (params.exposure != 0) pipeline->setLinearCC(exposure_transform(params.exposure));
      processor = pipeline->getProcessor(config, config->getCurrentContext());
      // The legacy pipeline has no direction of its own: invert the transforms it built.
      if (params.inverse)
        processor = config->getProcessor(processor->createGroupTransform(), direction);
    }
    return processor->getDefaultCPUProcessor();
  } catch (const OCIO::Exception& e) {
    throw InputError(m.config_path, "",
                     std::string("cannot build the display transform: ") + e.what());
  }
}

}  // namespace

OutputTransform::OutputTransform(const OutputTransformParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config_path = resolve_config_path(params.config);
  m.looks = params.looks;
  m.inverse = params.inverse;
  m.exposure = params.exposure;
  if (!is_valid_exposure(params.exposure))
    throw InputError("exposure " + std::to_string(params.exposure) +
                     " stops: must be finite and within +-64");
  OCIO::ConstConfigRcPtr config = open_config(m.config_path, &m.files);
  if (m.config_path.rfind("ocio://", 0) != 0) m.files.insert(m.files.begin(), m.config_path);

  // Names are checked here, not left to OCIO, so the error lists the choices.
  m.input_space = params.input_space.empty() ? OCIO::ROLE_SCENE_LINEAR : params.input_space;
  require_color_space(config, m.config_path, m.input_space);
  std::vector<std::string> looks;
  for (int i = 0; i < config->getNumLooks(); ++i) looks.push_back(config->getLookNameByIndex(i));
  for (const std::string& look : params.looks)
    if (!config->getLook(look.c_str()))
      throw InputError(m.config_path, "",
                       "unknown look '" + look + "' (choices: " +
                           (looks.empty() ? std::string("none") : join(looks)) + ")");
  const auto direction = params.inverse ? OCIO::TRANSFORM_DIR_INVERSE : OCIO::TRANSFORM_DIR_FORWARD;

  if (!params.output_space.empty()) {
    m.output_space = params.output_space;
    require_color_space(config, m.config_path, m.output_space);
    m.cpu = colour_space_processor(config, m, params, direction);
    return;
  }
  choose_display_and_view(config, params, m);
  m.cpu = display_processor(config, m, params, direction);
}

OutputTransform::~OutputTransform() = default;
OutputTransform::OutputTransform(OutputTransform&&) noexcept = default;
OutputTransform& OutputTransform::operator=(OutputTransform&&) noexcept = default;

const std::string& OutputTransform::config_path() const {
  return impl_->config_path;
}

const std::vector<std::string>& OutputTransform::files() const {
  return impl_->files;
}

std::vector<std::string> config_files(const std::string& config) {
  const std::string path = resolve_config_path(config);
  std::vector<std::string> files;
  open_config(path, &files);
  if (path.rfind("ocio://", 0) != 0) files.insert(files.begin(), path);
  return files;
}
const std::string& OutputTransform::input_space() const {
  return impl_->input_space;
}
const std::string& OutputTransform::display() const {
  return impl_->display;
}
const std::string& OutputTransform::view() const {
  return impl_->view;
}
const std::string& OutputTransform::output_space() const {
  return impl_->output_space;
}

std::string OutputTransform::description() const {
  const Impl& m = *impl_;
  std::string target = m.output_space.empty() ? m.display + " / " + m.view : m.output_space;
  std::string s = m.inverse ? target + " -> " + m.input_space : m.input_space + " -> " + target;
  if (!m.looks.empty()) s += " (looks: " + join(m.looks) + ")";
  if (m.exposure != 0) {
    char stops[32];
    std::snprintf(stops, sizeof stops, "%+g", m.exposure);
    s += std::string(" (exposure ") + stops + " stops)";
  }
  return s;
}

void OutputTransform::apply_rgb(float* rgb, size_t pixels) const {
  constexpr size_t kChunk = 4096;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, kChunk),
                    [&](const tbb::blocked_range<size_t>& r) {
                      OCIO::PackedImageDesc desc(rgb + 3 * r.begin(), long(r.size()), 1, 3);
                      impl_->cpu->apply(desc);
                    });
}

void OutputTransform::apply(Image& image) const {
  const char* names[3] = {"R", "G", "B"};
  std::vector<float>* channels[3];
  for (int c = 0; c < 3; ++c) {
    ImageChannel* channel = image.find(names[c]);
    if (!channel) throw Error(std::string("image has no ") + names[c] + " channel to transform");
    channels[c] = &channel->values;
  }
  const size_t n = image.pixel_count();
  std::vector<float> rgb(3 * n);
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < n; ++i) rgb[3 * i + size_t(c)] = (*channels[c])[i];
  apply_rgb(rgb.data(), n);
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < n; ++i) (*channels[c])[i] = rgb[3 * i + size_t(c)];
}

// The image's R, G, B through the processor, in one parallel pass over chunks of pixels
// (interleave, transform, hand over): a copy of the image and two serial passes took a fifth of
// a default render's time. `put(i, rgb, alpha)` takes pixel i's transformed values.
template <class Put>
void transform_pixels(const OCIO::ConstCPUProcessorRcPtr& cpu, const Image& image, bool keep_alpha,
                      const Put& put) {
  const char* names[3] = {"R", "G", "B"};
  const std::vector<float>* channels[3];
  for (int c = 0; c < 3; ++c) {
    const ImageChannel* channel = image.find(names[c]);
    if (!channel) throw Error(std::string("image has no ") + names[c] + " channel to transform");
    channels[c] = &channel->values;
  }
  const ImageChannel* alpha = keep_alpha ? image.find("A") : nullptr;
  const size_t n = image.pixel_count();
  constexpr size_t kChunk = 4096;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kChunk),
                    [&](const tbb::blocked_range<size_t>& r) {
                      std::vector<float> rgb(3 * r.size());
                      for (size_t i = r.begin(); i < r.end(); ++i)
                        for (int c = 0; c < 3; ++c)
                          rgb[3 * (i - r.begin()) + size_t(c)] = (*channels[c])[i];
                      OCIO::PackedImageDesc desc(rgb.data(), long(r.size()), 1, 3);
                      cpu->apply(desc);
                      for (size_t i = r.begin(); i < r.end(); ++i)
                        put(i, &rgb[3 * (i - r.begin())], alpha ? alpha->values[i] : 1.0f);
                    });
}

std::vector<uint8_t> OutputTransform::to_8bit(const Image& image, bool keep_alpha) const {
  std::vector<uint8_t> out(4 * image.pixel_count());
  transform_pixels(impl_->cpu, image, keep_alpha, [&](size_t i, const float* rgb, float a) {
    for (int c = 0; c < 3; ++c) out[4 * i + size_t(c)] = quantise_to_8bit(rgb[c]);
    out[4 * i + 3] = quantise_to_8bit(a);
  });
  return out;
}

DisplayPixels OutputTransform::to_display(const Image& image, bool keep_alpha) const {
  DisplayPixels p;
  p.width = image.width, p.height = image.height, p.alpha = keep_alpha && image.find("A");
  const size_t channels = p.alpha ? 4 : 3;
  p.values.resize(channels * image.pixel_count());
  transform_pixels(impl_->cpu, image, p.alpha, [&](size_t i, const float* rgb, float a) {
    for (size_t c = 0; c < 3; ++c) p.values[channels * i + c] = rgb[c];
    if (p.alpha) p.values[channels * i + 3] = a;
  });
  return p;
}

}  // namespace penumbra::color
