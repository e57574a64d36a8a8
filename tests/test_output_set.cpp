// The output set: all outputs or none, targets kept as they are (modes, links), inputs never
// replaced, temporaries never left behind.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "penumbra/cancel.h"
#include "penumbra/error.h"
#include "penumbra/file_write.h"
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
// A write that fails as a full disk would, after `bytes` bytes.
struct FullDiskAfter {
  explicit FullDiskAfter(uint64_t bytes) { set_write_limit_for_testing(bytes); }
  ~FullDiskAfter() { set_write_limit_for_testing(std::nullopt); }
};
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
    set.write(a, "new a");
    {
      const FullDiskAfter full(2);
      CHECK_THROWS_WITH(set.write(b, "new b"), Catch::Contains("No space left on device"));
    }
    CHECK_THROWS_WITH(set.commit(), Catch::Contains("not written"));
  }
  CHECK(slurp(a) == "old a");
  CHECK(slurp(b) == "old b");
  CHECK(entries(dir) == 2);  // no temporary left behind
  {
    OutputSet set;
    set.add(a);
    set.add(b);
    set.write(a, "new a");
    set.write(b, "new b");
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
    set.write(a, "new");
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
    set.write(link, "through the link");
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
    set.write(hard, "both names");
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
  set.write(name, "x");
  const std::string seen = std::filesystem::path(set.temporary_path(name)).filename().string();
  set.commit();
  CHECK(seen.size() <= 255);
  CHECK(std::filesystem::path(seen).extension() == ".exr");
  CHECK(slurp(name) == "x");
  CHECK_THROWS_WITH(OutputSet().add(dir.file(std::string(256, 'n'))),
                    Catch::Contains("longer than the file system allows"));
}

TEST_CASE("a new file named two ways is one output", "[output]") {
  ScratchDir dir;
  std::filesystem::create_directory_symlink(dir.path(), dir.file("self"));
  OutputSet set;
  set.add(dir.file("x.exr"));
  CHECK_THROWS_WITH(set.add(dir.file("self/x.exr")), Catch::Contains("also given as output"));
  set.add(dir.file("self/y.exr"));  // another name in the same directory is another file
  OutputSet batch;
  batch.add(dir.file("m.exr"), OutputSet::no_stdout, "a/m.obj");
  CHECK_THROWS_WITH(batch.add(dir.file("m.exr"), OutputSet::no_stdout, "b/m.obj"),
                    Catch::Contains("is the output of both a/m.obj and b/m.obj"));
}

TEST_CASE("a write that fails at any byte leaves every target as it was", "[output]") {
  ScratchDir dir;
  const std::string a = dir.file("a.bin"), linked = dir.file("linked.bin");
  put(a, "old a");
  put(linked, "old linked");
  std::filesystem::create_hard_link(linked, dir.file("other-name.bin"));
  const std::string big(1000, 'x');
  for (uint64_t limit : {0, 1, 999, 1000, 1999}) {
    {
      OutputSet set;
      set.add(a);
      set.add(linked);  // two links: written in place
      const FullDiskAfter full(limit);
      try {
        set.write(a, big);
        set.write(linked, big);
        set.commit();
        FAIL("the set committed with only " << limit << " bytes of room");
      } catch (const Error& e) {
        CHECK_THAT(e.what(), Catch::Contains("No space left on device"));
      }
    }
    CHECK(slurp(a) == "old a");
    CHECK(slurp(linked) == "old linked");
    CHECK(entries(dir) == 3);
  }
  {
    const FullDiskAfter room(2000);
    OutputSet set;
    set.add(a);
    set.add(linked);
    set.write(a, big);
    set.write(linked, big);
    set.commit();
  }
  CHECK(slurp(a) == big);
  CHECK(slurp(dir.file("other-name.bin")) == big);
}

TEST_CASE("a rename that fails puts back the outputs renamed before it", "[output]") {
  ScratchDir dir;
  const std::string a = dir.file("a.txt"), b = dir.file("b.txt");
  put(a, "old a");
  OutputSet set;
  set.add(a);
  set.add(b);
  set.write(a, "new a");
  set.write(b, "new b");
  std::filesystem::create_directory(b);  // appears during the run
  CHECK_THROWS_WITH(set.commit(), Catch::Contains("a directory appeared during the run"));
  CHECK(slurp(a) == "old a");
}

TEST_CASE("an output path whose temporary would be too long is refused when added", "[output]") {
  ScratchDir dir;
  // Directories of 200-byte names down to a path of about 4,080 bytes: the target fits in
  // PATH_MAX, its temporary's path would not.
  std::string deep = dir.path().string();
  while (deep.size() < 3900) {
    deep += "/" + std::string(200, 'd');
    std::filesystem::create_directory(deep);
  }
  const std::string target = deep + "/" + std::string(4080 - deep.size(), 'n');
  REQUIRE(target.size() < 4095);
  CHECK_THROWS_WITH(OutputSet().add(target), Catch::Contains("its temporary file's path"));
}

TEST_CASE("temporaries of a killed run are removed by the next run in that directory", "[output]") {
  ScratchDir dir;
  const std::string out = dir.file("out.exr");
  const pid_t child = ::fork();
  if (child == 0) {  // a run killed while its output is written: SIGKILL cannot be caught
    OutputSet set;
    set.add(out);
    set.write(out, "partial");
    ::raise(SIGKILL);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(entries(dir) == 1);  // its temporary
  const std::string foreign = dir.file(".out.penumbra-tmp-00000000-1-0.exr");
  const std::string unrelated = dir.file(".notes.txt");
  put(foreign, "another host's");
  put(unrelated, "a user's");
  OutputSet next;
  next.add(dir.file("other.exr"));  // the first output of this process in that directory
  CHECK(entries(dir) == 2);
  CHECK(std::filesystem::exists(foreign));
  CHECK(std::filesystem::exists(unrelated));
  CHECK(!std::filesystem::exists(out));
}
