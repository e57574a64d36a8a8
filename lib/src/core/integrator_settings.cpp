#include "penumbra/integrator_settings.h"

#include "penumbra/error.h"

namespace penumbra {

IntegratorSettings IntegratorSettings::over(const IntegratorSettings& f) const {
  IntegratorSettings r = *this;
  auto fill = [](auto& mine, const auto& theirs) {
    if (!mine) mine = theirs;
  };
  fill(r.type, f.type);
  fill(r.samples_per_pixel, f.samples_per_pixel);
  fill(r.seed, f.seed);
  fill(r.reflection_depth, f.reflection_depth);
  fill(r.patch_samples, f.patch_samples);
  fill(r.split, f.split);
  fill(r.initial_patches, f.initial_patches);
  fill(r.illumination_threshold, f.illumination_threshold);
  fill(r.noise_threshold, f.noise_threshold);
  fill(r.max_depth, f.max_depth);
  fill(r.samples_per_patch, f.samples_per_patch);
  fill(r.packets, f.packets);
  fill(r.block_size, f.block_size);
  fill(r.boundary_value, f.boundary_value);
  fill(r.complex_samples, f.complex_samples);
  fill(r.complex_probes, f.complex_probes);
  return r;
}

AdaptiveParams IntegratorSettings::adaptive() const {
  AdaptiveParams a;
  if (patch_samples) a.patch_samples = *patch_samples;
  if (split) a.split = *split;
  if (initial_patches) a.initial_patches = *initial_patches;
  if (illumination_threshold) a.illumination_threshold = *illumination_threshold;
  if (noise_threshold) a.noise_threshold = *noise_threshold;
  if (max_depth) a.max_depth = *max_depth;
  a.samples_per_patch =
      samples_per_patch ? *samples_per_patch : (a.patch_samples == PatchSamples::jittered ? 2 : 1);
  if (packets) a.packets = *packets;
  if (block_size) a.block_size = *block_size;
  if (boundary_value) a.boundary_value = *boundary_value;
  if (complex_samples) a.complex_samples = *complex_samples;
  if (complex_probes) a.complex_probes = *complex_probes;

  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw InputError(what);
  };
  check(a.initial_patches >= 1 && a.initial_patches <= a.max_initial_patches,
        "initial patches out of range (1.." + std::to_string(a.max_initial_patches) + ")");
  check(a.illumination_threshold >= 0 && a.illumination_threshold <= 1,
        "illumination threshold out of range [0, 1]");
  check(a.noise_threshold >= 0 && a.noise_threshold <= 4, "noise threshold out of range [0, 4]");
  check(a.max_depth >= 0 && a.max_depth <= 16, "max depth out of range (0..16)");
  check(a.samples_per_patch >= 1 && a.samples_per_patch <= 4,
        "samples per patch out of range (1..4)");
  check(a.block_size == 0 || a.block_size == 4 || a.block_size == 8 || a.block_size == 16,
        "block size must be 4, 8, 16 or off");
  check(a.complex_samples >= 0 && a.complex_samples <= 4096,
        "complex samples out of range (0..4096)");
  check(a.complex_probes >= 0 && a.complex_probes <= 16, "complex probes out of range (0..16)");
  return a;
}

const char* integrator_name(IntegratorType type) {
  switch (type) {
    case IntegratorType::brute:
      return "brute";
    case IntegratorType::ratio:
      return "ratio";
    case IntegratorType::adaptive:
      return "adaptive";
  }
  return "unknown";
}

IntegratorType parse_integrator(const std::string& name) {
  if (name == "brute") return IntegratorType::brute;
  if (name == "ratio") return IntegratorType::ratio;
  if (name == "adaptive") return IntegratorType::adaptive;
  throw InputError("unknown integrator '" + name + "' (choices: adaptive, brute, ratio)");
}

PatchSamples parse_patch_samples(const std::string& name) {
  if (name == "corner") return PatchSamples::corner;
  if (name == "jittered") return PatchSamples::jittered;
  throw InputError("unknown patch sample placement '" + name + "' (choices: corner, jittered)");
}

PatchSplit parse_patch_split(const std::string& name) {
  if (name == "midpoint") return PatchSplit::midpoint;
  if (name == "even") return PatchSplit::even;
  throw InputError("unknown patch split '" + name + "' (choices: midpoint, even)");
}

int parse_block_size(const std::string& value) {
  if (value == "off") return 0;
  if (value == "4" || value == "8" || value == "16") return std::stoi(value);
  throw InputError("block size must be 4, 8, 16 or off, not '" + value + "'");
}

}  // namespace penumbra
