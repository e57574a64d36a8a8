#pragma once
// A run's outputs as one transaction. Every output path is checked when it is added, before any
// work; each output is written to a temporary file beside its target; only when every one is
// complete are they put in place, and a run that fails or is cancelled touches none of them.
//
//   OutputSet outputs;
//   outputs.add_input(scene_path);          // an output may not replace an input
//   outputs.add(exr_path);                  // checked now: InputError names the path
//   outputs.add(png_path, OutputSet::allow_stdout);
//   ... render ...
//   outputs.write(exr_path, [&](const std::string& file) { write_exr(file, image); });
//   outputs.write(png_path, [&](const std::string& file) { write_png(file, ...); });
//   outputs.commit();                       // all in place, or an exception and none
//
// What a target is decides how it is written:
// - a new or existing regular file: replaced by rename, keeping an existing file's mode (and its
//   owner where the process may set it); a file with several hard links is written in place
//   instead, so that every link sees the new contents;
// - a symbolic link: written through to the file it points to, the link itself stays;
// - a FIFO, a character device or "-" (standard output, where allowed): written directly at
//   commit, never replaced (such a target cannot be written atomically);
// - a directory, a block device, a socket, a missing or unwritable directory, a name longer than
//   the file system allows, an input of the run or another output: refused when added.

#include <functional>
#include <memory>
#include <string>

namespace penumbra {

class OutputSet {
 public:
  OutputSet();
  ~OutputSet();  ///< removes the temporary files of a set that was not committed
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// A file the run reads: no output, added before or after, may be it (by identity, so links
  /// and other spellings of the same file count). A path that does not exist is ignored.
  void add_input(const std::string& path);

  enum StdoutPolicy { no_stdout, allow_stdout };
  /// Adds an output and checks it; throws InputError naming the path and what is wrong. With
  /// allow_stdout, "-" means standard output.
  void add(const std::string& path, StdoutPolicy policy = no_stdout);

  /// Writes output `path` (added before) by calling write(file) with a temporary file name that
  /// keeps the target's extension (some writers choose the format from it). Nothing is visible
  /// at the target yet. When write throws, its temporary file is removed and the exception
  /// propagates.
  void write(const std::string& path, const std::function<void(const std::string& file)>& write);

  /// Puts every written output in place: direct targets first (they are the ones that can still
  /// fail: a full device, a closed pipe), then the renames. Throws CancelledError, without
  /// touching any target, when a cancel was requested; throws Error when an output was added
  /// but not written.
  void commit();

  /// True when one of the outputs is standard output ("-"): messages such as "wrote FILE" must
  /// then go elsewhere.
  bool writes_stdout() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra
