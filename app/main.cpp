// penumbra: render meshes and scenes with soft shadows from linear and area lights.
// One subcommand per job; `penumbra SUBCOMMAND --help` documents each.

#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "commands.h"
#include "penumbra/color/image_io.h"
#include "penumbra/plugin.h"
#include "penumbra/version.h"
#include "signals.h"

namespace {

void print_usage(FILE* out) {
  std::fprintf(out,
               "penumbra %s: soft shadows from linear and area lights\n"
               "\n"
               "usage: penumbra COMMAND [OPTIONS]\n"
               "\n"
               "commands:\n"
               "  render   render a scene file or a bare mesh to a linear EXR and a display PNG\n"
               "  compare  measure a render's error against a reference render\n"
               "  color    apply an OpenColorIO transform to an EXR or PNG image\n"
               "  convert  convert a mesh between OBJ, PLY, OFF, STL and OM\n"
               "  info     describe meshes and scenes: counts, bounds, defects, lights\n"
               "\n"
               "`penumbra COMMAND --help` describes a command's options. Plugins named by\n"
               "PENUMBRA_PLUGIN_PATH (shared libraries, or directories of them) add formats.\n",
               PENUMBRA_VERSION_STRING);
}

int run(const std::string& command, const std::vector<std::string>& args) {
  using namespace penumbra::app;
  if (command == "render") return render_command(args);
  if (command == "compare") return compare_command(args);
  if (command == "color") return color_command(args);
  if (command == "convert") return convert_command(args);
  if (command == "info") return info_command(args);
  std::fprintf(stderr, "penumbra: unknown command '%s'\n\n", command.c_str());
  print_usage(stderr);
  return kUsage;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace penumbra::app;
  guard_standard_descriptors();  // before anything opens a file
  if (argc < 2) {
    print_usage(stderr);
    return kUsage;
  }
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (command == "--help" || command == "-h" || command == "help") {
    print_usage(stdout);
    return finish_standard_output("help", kOk, kFailure);
  }
  if (command == "--version") {
    std::printf("penumbra %s\n", PENUMBRA_VERSION_STRING);
    return finish_standard_output("--version", kOk, kFailure);
  }
  install_signal_handlers();
  // A tile's buffers (its shading points, its anti-aliasing layers) are freed when it is done
  // and asked for again by the next: glibc gave the top of the heap back to the system at
  // every free and took page faults to fill it again, 22% of a 32-pixel-tile render of the
  // bunny on its ground (docs/BENCHMARKS_HISTORY.md). Kept instead, up to these sizes.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  penumbra::color::register_image_readers();  // sky maps
  // Plugins first: their formats are then known to every command.
  try {
    penumbra::load_plugins_from_environment();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra: PENUMBRA_PLUGIN_PATH: %s\n", e.what());
    return kFailure;
  }
  // A failed write to stdout is said. It fails the commands whose result is what they print
  // (info, compare: 4 is its error, as idiff's); render, color and convert print only "wrote"
  // lines there, their results are files (and "-" outputs are checked where written).
  const int code = run(command, args);
  const bool prints_result = command == "info" || command == "compare";
  return finish_standard_output(command.c_str(), code,
                                command == "compare" ? 4
                                : prints_result      ? kFailure
                                                     : code);
}
