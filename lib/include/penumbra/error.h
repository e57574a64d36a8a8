#pragma once
// Penumbra's exception types. Every failure a user can cause (a bad file, a bad option) is an
// InputError whose message names the file and, where there is one, the element that is wrong.

#include <stdexcept>
#include <string>

namespace penumbra {

/// Base of every exception Penumbra throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: a missing, unreadable or malformed file, or a parameter out of range.
/// what() reads "FILE: WHERE: WHAT" (WHERE may be empty).
class InputError : public Error {
 public:
  InputError(const std::string& file, const std::string& where, const std::string& what)
      : Error(compose(file, where, what)), file_(file) {}
  explicit InputError(const std::string& what) : Error(what) {}
  /// The file the error is about (empty when it is about a parameter).
  const std::string& file() const { return file_; }

 private:
  static std::string compose(const std::string& file, const std::string& where,
                             const std::string& what) {
    std::string s = file;
    if (!where.empty()) s += (s.empty() ? "" : ": ") + where;
    return s + (s.empty() ? "" : ": ") + what;
  }
  std::string file_;
};

/// A render was cancelled through RenderParams::cancel.
class CancelledError : public Error {
 public:
  CancelledError() : Error("cancelled") {}
};

}  // namespace penumbra
