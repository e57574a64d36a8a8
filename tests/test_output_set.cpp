// The output set: all outputs or none, targets kept as they are (modes, links), inputs never
// replaced, temporaries never left behind.

#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "penumbra/cancel.h"
#include "penumbra/error.h"
#include "penumbra/output_set.h"
#include "test_util.h"

using namespace penumbra;
using penumbra::test::ScratchDir;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void put(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
auto writes(const std::string& text) {
  return [text](const std::string& file) { put(file, text); };
}
size_t entries(const ScratchDir& dir) {
  const std::filesystem::directory_iterator all(dir.path());
  return size_t(std::distance(begin(all), end(all)));
}
}  // namespace

TEST_CASE("an output set puts all its outputs in place, or none", "[output]") {
  ScratchDir dir;
  const std::string a = dir.file("a.txt"), b = dir.file("b.txt");
  put(a, "old a");
  put(b, "old b");
  {
    OutputSet set;
    set.add(a);
    set.add(b);
    set.write(a, writes("new a"));
    CHECK_THROWS_AS(set.write(b, [](const std::string&) { throw Error("disk on fire"); }), Error);
    CHECK_THROWS_WITH(set.commit(), Catch::Contains("not written"));
  }
  CHECK(slurp(a) == "old a");
  CHECK(slurp(b) == "old b");
  CHECK(entries(dir) == 2);  // no temporary left behind
  {
    OutputSet set;
    set.add(a);
    set.add(b);
    set.write(a, writes("new a"));
    set.write(b, writes("new b"));
    CHECK(slurp(a) == "old a");  // nothing visible before the commit
    set.commit();
  }
  CHECK(slurp(a) == "new a");
  CHECK(slurp(b) == "new b");
  CHECK(entries(dir) == 2);
}

TEST_CASE("a cancelled output set touches nothing", "[output]") {
  ScratchDir dir;
  const std::string a = dir.file("a.txt");
  put(a, "old");
  {
    OutputSet set;
    set.add(a);
    set.write(a, writes("new"));
    request_cancel();
    CHECK_THROWS_AS(set.commit(), CancelledError);
    clear_cancel();
  }
  CHECK(slurp(a) == "old");
  CHECK(entries(dir) == 1);
}

TEST_CASE("an output set refuses inputs, duplicates and unwritable places before any work",
          "[output]") {
  ScratchDir dir;
  const std::string input = dir.file("mesh.obj"), link = dir.file("link.obj");
  put(input, "v 0 0 0\n");
  std::filesystem::create_symlink(input, link);
  OutputSet set;
  set.add_input(input);
  CHECK_THROWS_WITH(set.add(link), Catch::Contains("is an input of this run"));
  CHECK_THROWS_WITH(set.add(dir.file("none/x.exr")), Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(set.add(dir.path().string()), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(set.add("-"), Catch::Contains("standard output cannot take"));
  set.add(dir.file("out.exr"));
  CHECK_THROWS_WITH(set.add(dir.file("./out.exr")), Catch::Contains("also given as output"));
  // An input learnt after the output (a scene's meshes) is checked too.
  const std::string later = dir.file("later.obj");
  put(later, "v 0 0 0\n");
  set.add(later);
  CHECK_THROWS_WITH(set.add_input(later), Catch::Contains("later.obj: is an input"));
}

TEST_CASE("an output keeps its mode and its links", "[output]") {
  ScratchDir dir;
  const std::string file = dir.file("private.json"), link = dir.file("link.json"),
                    hard = dir.file("hard.json");
  put(file, "old");
  ::chmod(file.c_str(), 0600);
  std::filesystem::create_symlink(file, link);
  {
    OutputSet set;
    set.add(link);
    set.write(link, writes("through the link"));
    set.commit();
  }
  CHECK(std::filesystem::is_symlink(link));
  CHECK(slurp(file) == "through the link");
  struct stat st {};
  ::stat(file.c_str(), &st);
  CHECK((st.st_mode & 07777) == 0600);
  std::filesystem::create_hard_link(file, hard);
  {
    OutputSet set;
    set.add(hard);
    set.write(hard, writes("both names"));
    set.commit();
  }
  CHECK(slurp(file) == "both names");
  CHECK(std::filesystem::hard_link_count(file) == 2);
}

TEST_CASE("temporary names fit the file system's name limit", "[output]") {
  ScratchDir dir;
  const std::string name = dir.file(std::string(251, 'n') + ".exr");  // 255 bytes
  OutputSet set;
  set.add(name);
  std::string seen;
  set.write(name, [&](const std::string& file) {
    seen = std::filesystem::path(file).filename().string();
    put(file, "x");
  });
  set.commit();
  CHECK(seen.size() <= 255);
  CHECK(std::filesystem::path(seen).extension() == ".exr");
  CHECK(slurp(name) == "x");
  CHECK_THROWS_WITH(OutputSet().add(dir.file(std::string(256, 'n'))),
                    Catch::Contains("longer than the file system allows"));
}
