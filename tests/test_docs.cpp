// The documents say what the tables hold: every integrator parameter a scene file may set is in
// docs/SCENE_FORMAT.md, so that a new parameter cannot land undocumented (five sky keys once
// did).

#include <catch2/catch.hpp>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "penumbra/parameters.h"

using namespace penumbra;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("SCENE_FORMAT.md lists every integrator parameter of every integrator", "[docs]") {
  const std::string doc = read_text(PENUMBRA_TEST_DATA_DIR "/../docs/SCENE_FORMAT.md");
  REQUIRE(doc.size() > 1000);
  // The keys the table's integrator rows name: `integrator.KEY`, and the `KEY`s beside it in
  // the first cell of the row.
  std::set<std::string> documented;
  std::istringstream lines(doc);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| `integrator.", 0) != 0) continue;
    const std::string cell = line.substr(0, line.find('|', 1));
    for (size_t at = cell.find('`'); at != std::string::npos; at = cell.find('`', at + 1)) {
      const size_t end = cell.find('`', at + 1);
      if (end == std::string::npos) break;
      std::string key = cell.substr(at + 1, end - at - 1);
      if (key.rfind("integrator.", 0) == 0) key = key.substr(11);
      documented.insert(key);
      at = end;
    }
  }
  CHECK(documented.count("type"));
  size_t checked = 0;
  for (const std::string& name : integrator_names())
    for (const ParameterInfo& p : integrator_parameters(name)) {
      INFO(name << "'s parameter " << p.key);
      CHECK(documented.count(p.key) == 1);
      ++checked;
    }
  CHECK(checked > 30);
}
