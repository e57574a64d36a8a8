#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>

#include "penumbra/error.h"
#include "penumbra/plugin.h"

namespace penumbra {
namespace fs = std::filesystem;

void load_plugin(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::error_code ec;
  const std::string key = fs::weakly_canonical(path, ec).string();
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(key)) return;
  if (!fs::is_regular_file(path, ec)) throw Error(path + ": plugin not found");
  // Never unloaded: the loaders it registers live in it.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw Error(path + ": cannot load plugin: " + ::dlerror());
  auto entry = reinterpret_cast<void (*)()>(::dlsym(handle, kPluginEntryPoint));
  if (!entry)
    throw Error(path + ": not a Penumbra plugin (no " + std::string(kPluginEntryPoint) + ")");
  entry();
  loaded.insert(key);
}

std::vector<std::string> load_plugins_from_environment() {
  std::vector<std::string> files;
  const char* env = std::getenv("PENUMBRA_PLUGIN_PATH");
  if (!env || !*env) return files;
  std::stringstream list(env);
  std::string item;
  while (std::getline(list, item, ':')) {
    if (item.empty()) continue;
    std::error_code ec;
    if (fs::is_directory(item, ec)) {
      std::vector<std::string> in_dir;
      for (const auto& e : fs::directory_iterator(item, ec))
        if (e.path().extension() == ".so") in_dir.push_back(e.path().string());
      std::sort(in_dir.begin(), in_dir.end());
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else {
      files.push_back(item);
    }
  }
  for (const std::string& f : files) load_plugin(f);
  return files;
}

}  // namespace penumbra
