// Fuzz target: output sets (penumbra/output_set.h) over trees of files, directories and symbolic
// links that the input describes, with outputs at paths it chooses and writes that may fail.
// What must hold: a set that does not commit leaves the tree exactly as it was (no file
// changed, no temporary left); one that commits puts each output's bytes where its path leads
// and changes nothing else; an input is never replaced.
//
// The input, line by line: "f NAME", "d NAME", "l NAME TARGET" build the tree (in a scratch
// directory; names are made of [a-z0-9._/-], never absolute, never ".."); "i NAME" marks an
// input; "o NAME" adds an output; "x NAME" adds an output whose write fails part way (the disk
// full after a few bytes: penumbra/file_write.h); "h NAME TARGET" makes a hard link (an output
// written in place); "w N" lets the commit write only N bytes; "c" ends the list.
// (Names never start a component with a dot: those are the temporaries looked for.)

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "penumbra/error.h"
#include "penumbra/file_write.h"
#include "penumbra/output_set.h"

namespace fs = std::filesystem;

namespace {

// A name confined to the scratch directory, or empty.
std::string clean_name(const std::string& raw) {
  std::string name;
  for (char c : raw.substr(0, 48))
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-' ||
        c == '/')
      name += c;
  while (!name.empty() && name.front() == '/') name.erase(0, 1);
  // No component starts with a dot: those are the output set's temporaries (".NAME.tmp-PID-N").
  std::string out;
  for (const auto& part : fs::path(name)) {
    std::string p = part.string();
    if (p.empty()) continue;
    if (p[0] == '.') p[0] = '_';
    out += (out.empty() ? "" : "/") + p;
  }
  return out;
}

// Everything below `root`: type, link target or file contents.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> tree;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); it != fs::end(it); it.increment(ec)) {
    const fs::path rel = fs::relative(it->path(), root, ec);
    const auto status = fs::symlink_status(it->path(), ec);
    std::string what;
    if (fs::is_symlink(status)) {
      what = "l:" + fs::read_symlink(it->path(), ec).string();
    } else if (fs::is_directory(status)) {
      what = "d";
    } else {
      std::ifstream in(it->path(), std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      struct stat st {};
      ::lstat(it->path().c_str(), &st);
      what = "f" + std::to_string(st.st_mode & 07777) + ":" + s.str();
    }
    tree[rel.string()] = what;
  }
  return tree;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* tmp = std::getenv("TMPDIR");
  const fs::path root =
      fs::path(tmp && *tmp ? tmp : "/tmp") / ("penumbra-fuzz-out-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(root, ec);
  fs::create_directories(root);

  struct Output {
    std::string name;
    bool fails;
  };
  std::vector<std::string> inputs;
  std::vector<Output> outputs;
  std::optional<uint64_t> commit_room;
  std::istringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  int count = 0;
  for (std::string line; std::getline(lines, line) && count < 24; ++count) {
    std::istringstream words(line);
    std::string op, a, b;
    words >> op >> a >> b;
    const std::string name = clean_name(a), target = clean_name(b);
    if (op == "c") break;
    if (op == "w") commit_room = std::strtoull(a.c_str(), nullptr, 10) % 64;
    if (name.empty()) continue;
    const fs::path at = root / name;
    if (op == "f" || op == "d" || op == "l") fs::create_directories(at.parent_path(), ec);
    if (op == "f") std::ofstream(at) << "old " << name;
    if (op == "d") fs::create_directories(at, ec);
    if (op == "l" && !target.empty()) fs::create_symlink(target, at, ec);
    if (op == "h" && !target.empty()) fs::create_hard_link(root / target, at, ec);
    if (op == "i") inputs.push_back(name);
    if (op == "o" || op == "x") outputs.push_back({name, op == "x"});
  }

  const std::map<std::string, std::string> before = snapshot(root);
  bool committed = false;
  std::vector<std::pair<std::string, std::string>> written;  // path, bytes
  {
    penumbra::OutputSet set;
    try {
      for (const std::string& input : inputs) set.add_input((root / input).string());
      for (const Output& o : outputs) {
        const std::string path = (root / o.name).string();
        try {
          set.add(path);
        } catch (const penumbra::InputError&) {
          continue;  // refused: it must not be written
        }
        const std::string bytes = "new " + o.name;
        if (o.fails) penumbra::set_write_limit_for_testing(o.name.size() % 4);
        struct Reset {
          ~Reset() { penumbra::set_write_limit_for_testing(std::nullopt); }
        } reset;
        set.write(path, bytes);
        written.push_back({path, bytes});
      }
      penumbra::set_write_limit_for_testing(commit_room);
      set.commit();
      committed = true;
    } catch (const penumbra::Error&) {
    }
    penumbra::set_write_limit_for_testing(std::nullopt);
  }
  const std::map<std::string, std::string> after = snapshot(root);
  for (const auto& [name, what] : after)  // a temporary left behind
    if (fs::path(name).filename().string().rfind(".", 0) == 0) std::abort();
  if (!committed) {
    if (after != before) std::abort();  // a failed set touched the tree
  } else {
    for (const auto& [path, bytes] : written) {
      std::ifstream in(path, std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      if (s.str() != bytes) std::abort();  // an output is not where its path leads
    }
    for (const std::string& input : inputs) {
      const auto it = before.find(fs::path(input).lexically_normal().string());
      if (it != before.end() && after.count(it->first) && after.at(it->first) != it->second)
        std::abort();  // an input was replaced
    }
  }
  fs::remove_all(root, ec);
  return 0;
}
