#pragma once
// Outputs are written to a temporary name beside the target and renamed when
// complete: an interrupted program never leaves a file that looks finished.
//
//   frag::AtomicOutput out(opts.output, opts.force, inputs);
//   auto f = frag::h5::File::create(out.temp_path());
//   ... write ...
//   f.close(); out.commit();   // close (checked), then rename temp -> final
//
// If the object is destroyed without commit() (an exception), the temporary
// file is removed. The constructor refuses (output error) when the target
// exists and `force` is false, and always refuses when the target is one of the
// inputs (a program never modifies its input).
//
// Every output is locked for as long as its AtomicOutput (or OutputLock)
// lives: an exclusive flock(2) on NAME.lock beside it, which the kernel
// releases when the process ends, however it ends. A second run on the same
// output is refused (exit 5) naming the output; --force never breaks a lock.
//
// commit() refuses (output error, the temporary removed) a temporary whose
// HDF5 file is still open or whose close failed (frag/h5.h), so a write that
// failed anywhere, also in a flush or close, never reaches the final name.
#include <memory>
#include <string>
#include <vector>

namespace frag {

// A name beside `path`, in its folder: its file name with `suffix` appended,
// or, when that would pass the file system's 255 characters, the file name
// shortened and a hash of the whole name put before the suffix (so that two
// long names never share their temporaries or their lock).
std::string beside_path(const std::string& path, const std::string& suffix);

// The exclusive lock of one output (see above). Refuses (output error naming
// the output) when another process, or another OutputLock of this one, holds it.
class OutputLock {
 public:
  explicit OutputLock(const std::string& output);
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();  // removes the lock file, then releases the lock
  const std::string& lock_path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

class AtomicOutput {
 public:
  enum class Lock { yes, no };  // no: a file inside a folder that its tool holds locked already
  AtomicOutput(std::string final_path, bool force, const std::vector<std::string>& inputs = {},
               Lock lock = Lock::yes);
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  ~AtomicOutput();
  const std::string& temp_path() const { return temp_; }
  const std::string& final_path() const { return final_; }
  void commit();  // renames; output error if that fails or the temporary's writing failed

 private:
  std::string final_, temp_;
  std::unique_ptr<OutputLock> lock_;
  bool done_ = false;
};

// A folder written as a whole (stats' output): the files go to a temporary
// folder beside it, and commit() puts that folder in place of the old one in
// one step (the old contents stay intact until then, and whenever anything
// fails). Refuses, without `force`, a folder that holds any of `names` (what
// the tool writes); what else the old folder holds is carried over into the
// new one (hard links). Locked like any output.
class FolderOutput {
 public:
  FolderOutput(std::string final_dir, bool force, const std::vector<std::string>& names,
               const std::vector<std::string>& inputs = {});
  FolderOutput(const FolderOutput&) = delete;
  FolderOutput& operator=(const FolderOutput&) = delete;
  ~FolderOutput();  // removes the temporary folder unless committed
  const std::string& temp_dir() const { return temp_; }
  const std::string& final_dir() const { return final_; }
  std::string temp_path(const std::string& name) const;  // a file of the temporary folder
  void commit();

 private:
  std::string final_, temp_;
  std::vector<std::string> names_;
  std::unique_ptr<OutputLock> lock_;
  bool done_ = false;
};

// Writes `text` to `path` (created or truncated), every write and the close
// checked: an output error naming `name` (default: the path) and the system's
// reason if any fails.
void write_file(const std::string& path, const std::string& text, const std::string& name = "");

// Writes `text` to `path` atomically (temp + rename); for XDMF, CSV and other side files.
void write_text_atomic(const std::string& path, const std::string& text);

// Same path? (after resolving both; false if either does not exist)
bool same_file(const std::string& a, const std::string& b);

// A side file of an output (the XDMF beside an HDF5 file): the output's name
// without ".h5", then `suffix` and `ext` ("run.h5", "_particles", ".xdmf" ->
// "run_particles.xdmf"; an output not ending in .h5 keeps its whole name, so
// a side file is never the output itself).
std::string side_file_path(const std::string& output, const std::string& suffix, const std::string& ext);
// Side files follow the rules of outputs, checked before any work: refused
// (output error) when the side file is the output or one of the inputs, or
// exists and `force` is false.
void check_side_file(const std::string& side, const std::string& output, bool force,
                     const std::vector<std::string>& inputs);

}  // namespace frag
