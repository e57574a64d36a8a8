// The OCIO output stage. Config errors and unknown names are reported with the config's path and
// the names that do exist, so a user can fix the command line without opening the config.

#include "penumbra/color/output_transform.h"

#include <OpenColorIO/OpenColorIO.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>

#include "penumbra/error.h"

namespace penumbra::color {
namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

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

struct OutputTransform::Impl {
  std::string config_path, input_space, display, view;
  OCIO::ConstCPUProcessorRcPtr cpu;
};

OutputTransform::OutputTransform(const OutputTransformParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config_path = resolve_config_path(params.config);
  OCIO::ConstConfigRcPtr config;
  try {
    config = OCIO::Config::CreateFromFile(m.config_path.c_str());
    config->validate();
  } catch (const OCIO::Exception& e) {
    throw InputError(m.config_path, "", std::string("invalid OCIO config: ") + e.what());
  }

  // Names are checked here, not left to OCIO, so the error lists the choices.
  std::vector<std::string> spaces;
  for (int i = 0; i < config->getNumColorSpaces(); ++i)
    spaces.push_back(config->getColorSpaceNameByIndex(i));
  m.input_space = params.input_space.empty() ? OCIO::ROLE_SCENE_LINEAR : params.input_space;
  if (!config->getColorSpace(m.input_space.c_str()))
    throw InputError(
        m.config_path, "",
        "unknown colour space '" + m.input_space + "' (choices: " + join(spaces) + ")");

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

  std::vector<std::string> looks;
  for (int i = 0; i < config->getNumLooks(); ++i) looks.push_back(config->getLookNameByIndex(i));
  for (const std::string& look : params.looks)
    if (!config->getLook(look.c_str()))
      throw InputError(m.config_path, "",
                       "unknown look '" + look + "' (choices: " +
                           (looks.empty() ? std::string("none") : join(looks)) + ")");

  try {
    auto dvt = OCIO::DisplayViewTransform::Create();
    dvt->setSrc(m.input_space.c_str());
    dvt->setDisplay(m.display.c_str());
    dvt->setView(m.view.c_str());
    OCIO::ConstProcessorRcPtr processor;
    if (params.looks.empty()) {
      processor = config->getProcessor(dvt);
    } else {
      auto pipeline = OCIO::LegacyViewingPipeline::Create();
      pipeline->setDisplayViewTransform(dvt);
      pipeline->setLooksOverrideEnabled(true);
      pipeline->setLooksOverride(join(params.looks).c_str());
      processor = pipeline->getProcessor(config, config->getCurrentContext());
    }
    m.cpu = processor->getDefaultCPUProcessor();
  } catch (const OCIO::Exception& e) {
    throw InputError(m.config_path, "",
                     std::string("cannot build the display transform: ") + e.what());
  }
}

OutputTransform::~OutputTransform() = default;
OutputTransform::OutputTransform(OutputTransform&&) noexcept = default;
OutputTransform& OutputTransform::operator=(OutputTransform&&) noexcept = default;

const std::string& OutputTransform::config_path() const {
  return impl_->config_path;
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

void OutputTransform::apply_rgb(float* rgb, size_t pixels) const {
  constexpr size_t kChunk = 4096;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, kChunk),
                    [&](const tbb::blocked_range<size_t>& r) {
                      OCIO::PackedImageDesc desc(rgb + 3 * r.begin(), long(r.size()), 1, 3);
                      impl_->cpu->apply(desc);
                    });
}

std::vector<uint8_t> OutputTransform::to_8bit(const Image& image, bool keep_alpha) const {
  const size_t n = image.pixel_count();
  const auto& R = image.at("R").values;
  const auto& G = image.at("G").values;
  const auto& B = image.at("B").values;
  const ImageChannel* A = keep_alpha ? image.find("A") : nullptr;
  std::vector<float> rgb(3 * n);
  for (size_t i = 0; i < n; ++i) rgb[3 * i] = R[i], rgb[3 * i + 1] = G[i], rgb[3 * i + 2] = B[i];
  apply_rgb(rgb.data(), n);
  auto quantise = [](float v) {
    if (!(v > 0)) return uint8_t(0);  // also NaN
    if (v >= 1) return uint8_t(255);
    return uint8_t(v * 255.0f + 0.5f);
  };
  std::vector<uint8_t> out(4 * n);
  for (size_t i = 0; i < n; ++i) {
    out[4 * i + 0] = quantise(rgb[3 * i + 0]);
    out[4 * i + 1] = quantise(rgb[3 * i + 1]);
    out[4 * i + 2] = quantise(rgb[3 * i + 2]);
    out[4 * i + 3] = A ? quantise(A->values[i]) : 255;
  }
  return out;
}

}  // namespace penumbra::color
