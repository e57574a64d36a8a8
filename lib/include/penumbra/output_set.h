#pragma once
// A run's outputs as one transaction. Every output path is checked when it is added, before any
// work; each output's bytes go to a temporary file beside its target (or stay in memory for a
// target that cannot be replaced); only when every one is complete are they put in place, and
// a run that fails or is cancelled touches none of them.
//
//   OutputSet outputs;
//   outputs.add_input(scene_path);          // an output may not replace an input
//   outputs.add(exr_path);                  // checked now: InputError names the path
//   outputs.add(png_path, OutputSet::allow_stdout);
//   ... render ...
//   outputs.write(exr_path, color::encode_exr(image, ...));
//   outputs.write(png_path, color::encode_png(...));
//   outputs.commit();                       // all in place, or an exception and none
//
// What a target is decides how it is written:
// - a new or existing regular file: replaced by rename, keeping an existing file's mode (and its
//   owner where the process may set it); a file with several hard links is overwritten in place
//   instead, so that every link sees the new contents, after the room for the new contents is
//   reserved (a full disk fails before the file is touched);
// - a symbolic link: written through to the file it points to, the link itself stays;
// - a FIFO, a character device or "-" (standard output, where allowed): written directly at
//   commit, never replaced (such a target cannot be written atomically);
// - a directory, a block device, a socket, a missing or unwritable directory, a name longer than
//   the file system allows (its temporary's name included), an input of the run or another
//   output: refused when added.
// Two paths are the same file when they resolve to it: an existing file by its device and
// inode, a new one by its directory's device and inode and its name (so `x.exr`, `$PWD/x.exr`
// and `link-to-dot/x.exr` are one file).
//
// Temporaries are named `.NAME.penumbra-tmp-HOST-PID-N.EXT`. A run killed by SIGKILL leaves its
// own behind; the next run that writes into the same directory on the same host removes those
// whose process has ended.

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
  /// allow_stdout, "-" means standard output. `owner` (optional) says whose output it is (a
  /// batch's input), for the message when two owners' outputs are one file.
  void add(const std::string& path, StdoutPolicy policy = no_stdout, const std::string& owner = "");

  /// Writes output `path` (added before): `bytes` go to its temporary file (or are kept for a
  /// direct target); nothing is visible at the target yet. Throws Error naming the path when
  /// the write fails (a full disk); its temporary is then removed.
  void write(const std::string& path, std::string bytes);

  /// Puts every written output in place: direct targets first (they are the ones that can still
  /// fail: a full device, a closed pipe), then the renames; a rename that fails undoes the ones
  /// before it. Throws CancelledError, without touching any target, when a cancel was
  /// requested; throws Error when an output was added but not written.
  void commit();

  /// True when one of the outputs is standard output ("-"): messages such as "wrote FILE" must
  /// then go elsewhere.
  bool writes_stdout() const;

  /// The temporary file output `path`'s bytes go to before commit, or empty for a target
  /// written directly (for messages and tests).
  std::string temporary_path(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra
