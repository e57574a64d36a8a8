#pragma once
// OpenMesh's error stream, captured: its readers and writers report problems only on omerr() (and
// drop faces silently), so Penumbra reads what they said and puts it in its own messages.
// Included only by the geometry stage's files that call OpenMesh.

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <iostream>
#include <mutex>
#include <sstream>
#include <string>

namespace penumbra::geometry {

// OpenMesh's error stream is global. It is redirected once, for the life of the process, into a
// buffer that each read or write clears and then inspects (connecting per call would leak:
// OpenMesh's multiplexer does not free disconnected targets). Mesh IO is serialised because of it;
// it is not on any hot path.
inline std::mutex omerr_mutex;

class OmerrCapture {
 public:
  OmerrCapture() {
    buffer().str("");
    buffer().clear();
  }
  std::string text() {
    omerr().flush();
    std::string s = buffer().str();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  }

 private:
  static std::ostringstream& buffer() {
    static std::ostringstream* captured = [] {
      // OpenMesh chats on its log and output streams ("#bytes written"); a library must not.
      omlog().disable();
      omout().disable();
      // Its errors become part of our exception messages instead of going to stderr.
      omerr().disconnect(std::cerr);
      auto* b = new std::ostringstream;  // lives as long as OpenMesh's stream refers to it
      omerr().connect(*b);
      return b;
    }();
    return *captured;
  }
};

/// The first line of an OpenMesh message, at most 200 characters.
inline std::string first_line(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  return line.size() > 200 ? line.substr(0, 200) + "..." : line;
}

}  // namespace penumbra::geometry
