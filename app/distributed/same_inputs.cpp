#include "same_inputs.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace penumbra::app {
namespace {

constexpr char kFailed = 'E', kLoaded = 'D';

std::string file_digest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "unreadable";
  uint64_t h = 1469598103934665603ull;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i)
      h = (h ^ uint8_t(buffer[i])) * 1099511628211ull;
    if (!in) break;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// The report's lines: "FILE\tDIGEST".
std::vector<std::string> lines_of(const std::string& report) {
  std::vector<std::string> lines;
  std::istringstream in(report.substr(1));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

std::string load_report(const Scene* scene, const std::string& error) {
  if (!scene) return kFailed + error;
  std::string report(1, kLoaded);
  for (const std::string& file : scene->files) report += file + "\t" + file_digest(file) + "\n";
  return report;
}

std::string load_disagreement(const std::vector<std::string>& reports) {
  for (size_t rank = 0; rank < reports.size(); ++rank)
    if (!reports[rank].empty() && reports[rank][0] == kFailed)
      return "rank " + std::to_string(rank) + ": " + reports[rank].substr(1);
  const std::vector<std::string> mine = lines_of(reports.at(0));
  for (size_t rank = 1; rank < reports.size(); ++rank) {
    const std::vector<std::string> theirs = lines_of(reports[rank]);
    for (size_t i = 0; i < std::max(mine.size(), theirs.size()); ++i) {
      if (i < mine.size() && i < theirs.size() && mine[i] == theirs[i]) continue;
      const std::string& line = i < mine.size() ? mine[i] : theirs[i];
      const std::string file = line.substr(0, line.find('\t'));
      return "rank " + std::to_string(rank) + " read other contents than rank 0 under the name " +
             file + " (shared storage out of sync?); nothing rendered";
    }
  }
  return {};
}

}  // namespace penumbra::app
