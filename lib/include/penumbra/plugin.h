#pragma once
// Plugins: shared libraries that register scene loaders or mesh readers when loaded.
//
// A plugin defines one entry point, which calls register_scene_loader (scene_loader.h) or
// register_mesh_reader (mesh_io.h):
//
//   #include "penumbra/plugin.h"
//   PENUMBRA_PLUGIN(registry) { penumbra::register_mesh_reader("tri", read_tri_file); }
//
// and is built as a shared library that does not link Penumbra itself: it uses the Penumbra of
// the program that loads it (the `penumbra` program exports its symbols).

#include <string>
#include <vector>

/// Defines a plugin's entry point. `registry_unused` names nothing; it keeps the macro a
/// function definition.
#define PENUMBRA_PLUGIN(registry_unused) \
  extern "C" __attribute__((visibility("default"))) void penumbra_plugin_register()

namespace penumbra {

/// The entry point's name, as the loader looks it up.
constexpr const char* kPluginEntryPoint = "penumbra_plugin_register";

/// Loads one plugin and calls its entry point; loading the same file twice does nothing.
/// Throws Error naming the file when it cannot be loaded or has no entry point.
void load_plugin(const std::string& path);

/// Loads the plugins PENUMBRA_PLUGIN_PATH names: a colon-separated list of shared libraries
/// and of directories whose *.so files are all loaded (in name order). Returns the files
/// loaded. Throws Error as load_plugin does.
std::vector<std::string> load_plugins_from_environment();

}  // namespace penumbra
