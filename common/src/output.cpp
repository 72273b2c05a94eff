// Atomic outputs, locks and checked writes: see frag/output.h.
#include "frag/output.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "frag/error.h"
#include "frag/h5.h"

namespace fs = std::filesystem;

namespace frag {

namespace {
constexpr std::size_t kNameMax = 255;  // a file name's limit on the file systems we run on

std::string hash_text(const std::string& s) {  // FNV-1a, 64 bits, as 16 hex digits
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

// The name `name` takes before a suffix of up to `room` characters: itself, or
// shortened with "~HASH" (17 characters) when it would not fit in 255.
std::string stem_for(const std::string& name, std::size_t room) {
  if (name.size() + room <= kNameMax) return name;
  return name.substr(0, kNameMax - room - 17) + "~" + hash_text(name);
}

constexpr std::size_t kTempRoom = 15;  // ".tmp." and a pid of up to 10 digits

std::string sys_reason(int err) { return std::strerror(err); }

void check_file_name(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  if (name.size() > kNameMax)
    throw output_error("output '" + path + "': the file name has " + std::to_string(name.size()) +
                       " characters, above the limit of 255");
}
}  // namespace

std::string beside_path(const std::string& path, const std::string& suffix) {
  const fs::path p(path);
  return (p.parent_path() / (stem_for(p.filename().string(), suffix.size()) + suffix)).string();
}

// The temporary name of an output, beside it: NAME.tmp.PID (NAME shortened with
// a hash when that would pass 255 characters).
std::string temp_name_for(const std::string& final_path) {
  check_file_name(final_path);
  const fs::path p(final_path);
  return (p.parent_path() / (stem_for(p.filename().string(), kTempRoom) + ".tmp." + std::to_string(::getpid())))
      .string();
}

namespace {
// The temporaries of `final_path` that a killed run left (NAME.tmp.PID whose
// process is gone): --force removes them. A live process's are left alone.
void remove_stale_temporaries(const std::string& final_path) {
  const fs::path p(final_path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string prefix = stem_for(p.filename().string(), kTempRoom) + ".tmp.";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string f = entry.path().filename().string();
    if (f.size() <= prefix.size() || f.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = f.substr(prefix.size());
    if (pid.size() > 10 || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const long long n = std::stoll(pid);
    if (n == ::getpid() || (n <= 0x7fffffff && (::kill(static_cast<pid_t>(n), 0) == 0 || errno != ESRCH))) continue;
    std::error_code rm;
    fs::remove_all(entry.path(), rm);
  }
}
}  // namespace

// ---------------------------------------------------------------------------
OutputLock::OutputLock(const std::string& output) {
  check_file_name(output);
  path_ = beside_path(output, ".lock");
  for (int attempt = 0;; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw output_error("output '" + output + "': cannot create its lock file '" + path_ + "': " + sys_reason(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char pid[32] = {0};
      const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
      ::close(fd_);
      fd_ = -1;
      if (err == EWOULDBLOCK) {
        std::string who = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : std::string();
        if (who.find_first_not_of("0123456789") != std::string::npos) who.clear();
        throw output_error("output '" + output + "' is in use by another run" +
                           (who.empty() ? std::string() : " (process " + who + ")") + ", which holds its lock '" +
                           path_ + "'; wait until it ends (--force never takes over a live run's output)");
      }
      throw output_error("output '" + output + "': cannot lock '" + path_ + "': " + sys_reason(err));
    }
    // The file we locked must still be the one under the name (a run that ends
    // removes its lock file; one that opened it just before must try again).
    struct stat a {}, b {};
    if (::fstat(fd_, &a) == 0 && ::stat(path_.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino)
      break;
    ::close(fd_);
    fd_ = -1;
    if (attempt > 100) throw output_error("output '" + output + "': cannot lock '" + path_ + "' (it keeps changing)");
  }
  // The holder's pid, for the message a second run prints (the lock is the flock, not this).
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
  }
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

// ---------------------------------------------------------------------------
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (!fs::exists(a, ec) || !fs::exists(b, ec)) return false;
  return fs::equivalent(a, b, ec);
}

std::string side_file_path(const std::string& output, const std::string& suffix, const std::string& ext) {
  std::string base = output;
  if (base.size() > 3 && base.compare(base.size() - 3, 3, ".h5") == 0) base.resize(base.size() - 3);
  return base + suffix + ext;
}

void check_side_file(const std::string& side, const std::string& output, bool force,
                     const std::vector<std::string>& inputs) {
  std::error_code ec;
  if (side == output || same_file(side, output))
    throw output_error("side file '" + side + "' would be the output '" + output + "' itself");
  for (const auto& in : inputs)
    if (side == in || same_file(side, in))
      throw output_error("side file '" + side + "' of output '" + output + "' is the input '" + in +
                         "': a program never modifies its input; name the output otherwise");
  if (fs::exists(side, ec) && !force)
    throw output_error("side file '" + side + "' of output '" + output + "' exists; use --force to overwrite it");
  check_file_name(side);
}

AtomicOutput::AtomicOutput(std::string final_path, bool force, const std::vector<std::string>& inputs, Lock lock)
    : final_(std::move(final_path)) {
  if (final_.empty()) throw usage_error("no output file given (-o)");
  fs::path parent = fs::path(final_).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw output_error("output '" + final_ + "': folder '" + parent.string() + "' does not exist");
  for (const auto& in : inputs)
    if (same_file(in, final_))
      throw output_error("output '" + final_ + "' is the input '" + in + "': a program never modifies its input");
  if (lock == Lock::yes) lock_ = std::make_unique<OutputLock>(final_);
  const auto st = fs::symlink_status(final_, ec);
  if (fs::exists(st)) {
    if (!force) throw output_error("output '" + final_ + "' exists; use --force to overwrite it");
    if (!fs::is_regular_file(st))
      throw output_error("output '" + final_ + "' exists and is not a regular file; it is never replaced");
  }
  if (force) remove_stale_temporaries(final_);
  temp_ = temp_name_for(final_);
}

AtomicOutput::~AtomicOutput() {
  if (!done_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  const auto fail = [&](const std::string& why) {
    std::error_code ec;
    fs::remove(temp_, ec);
    done_ = true;
    throw output_error("cannot write '" + final_ + "' (temporary '" + temp_ + "'): " + why +
                       "; nothing was written under the name '" + final_ + "'");
  };
  if (h5::is_open(temp_))
    throw Error(ExitCode::internal, "'" + temp_ + "' committed while its HDF5 file is open (close it first)");
  const std::string failed = h5::take_write_failure(temp_);
  if (!failed.empty()) fail(failed);
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) fail("cannot rename it: " + ec.message());
  done_ = true;
}

// ---------------------------------------------------------------------------
FolderOutput::FolderOutput(std::string final_dir, bool force, const std::vector<std::string>& names,
                           const std::vector<std::string>& inputs)
    : final_(std::move(final_dir)) {
  if (final_.empty()) throw usage_error("no output folder given (-o)");
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  std::error_code ec;
  const fs::path parent = fs::path(final_).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw output_error("output folder '" + final_ + "': folder '" + parent.string() + "' does not exist");
  const std::string base = fs::path(final_).filename().string();
  if (base.empty() || base == "." || base == "..")
    throw output_error("output folder '" + final_ + "': name a folder of its own (it is replaced as a whole)");
  lock_ = std::make_unique<OutputLock>(final_);
  if (fs::exists(fs::symlink_status(final_, ec))) {
    if (!fs::is_directory(fs::symlink_status(final_, ec)))
      throw output_error("output '" + final_ + "' exists and is not a folder (this program writes a folder of files)");
    for (const auto& entry : fs::directory_iterator(final_, ec)) {
      const std::string f = entry.path().filename().string();
      bool ours = false;
      for (const auto& n : names) ours = ours || n == f;
      if (ours && !force)
        throw output_error("output folder '" + final_ + "' holds '" + f + "'; use --force to replace it");
    }
  }
  for (const auto& in : inputs)
    if (same_file(in, final_))
      throw output_error("output folder '" + final_ + "' is the input '" + in + "': a program never modifies its input");
  names_ = names;
  if (force) remove_stale_temporaries(final_);
  temp_ = temp_name_for(final_);
  fs::remove_all(temp_, ec);
  if (!fs::create_directory(temp_, ec))
    throw output_error("output folder '" + final_ + "': cannot create the temporary folder '" + temp_ +
                       "': " + ec.message());
}

FolderOutput::~FolderOutput() {
  if (!done_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

std::string FolderOutput::temp_path(const std::string& name) const { return (fs::path(temp_) / name).string(); }

void FolderOutput::commit() {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(temp_, ec)) {
    const std::string p = entry.path().string();
    if (h5::is_open(p))
      throw Error(ExitCode::internal, "'" + p + "' committed while its HDF5 file is open (close it first)");
    const std::string failed = h5::take_write_failure(p);
    if (!failed.empty())
      throw output_error("cannot write '" + (fs::path(final_) / entry.path().filename()).string() + "': " + failed +
                         "; the folder '" + final_ + "' is left as it was");
  }
  if (!fs::exists(fs::symlink_status(final_, ec)) || fs::is_empty(final_, ec)) {
    fs::rename(temp_, final_, ec);  // replaces an empty folder
    if (ec)
      throw output_error("cannot rename '" + temp_ + "' to '" + final_ + "': " + ec.message());
    done_ = true;
    return;
  }
  // What the old folder holds besides this program's files (a scene put
  // there, an input) is carried over, hard-linked (the old folder untouched).
  for (const auto& entry : fs::directory_iterator(final_, ec)) {
    const std::string f = entry.path().filename().string();
    bool ours = false;
    for (const auto& n : names_) ours = ours || n == f;
    if (ours) continue;
    std::error_code cp;
    fs::copy(entry.path(), fs::path(temp_) / f,
             fs::copy_options::recursive | fs::copy_options::create_hard_links | fs::copy_options::copy_symlinks, cp);
    if (cp) {
      cp.clear();
      fs::copy(entry.path(), fs::path(temp_) / f,
               fs::copy_options::recursive | fs::copy_options::copy_symlinks | fs::copy_options::overwrite_existing, cp);
    }
    if (cp)
      throw output_error("cannot carry '" + entry.path().string() + "' over into the new folder '" + final_ +
                         "': " + cp.message() + "; the folder is left as it was");
  }
  // Swap the new folder and the old one in one step, then remove the old one.
  if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) == 0) {
    done_ = true;
    fs::remove_all(temp_, ec);  // now the old contents
    return;
  }
  // A file system without the exchange: the old folder aside, the new one in, the old one removed.
  const std::string old = beside_path(final_, ".old." + std::to_string(::getpid()));
  fs::remove_all(old, ec);
  fs::rename(final_, old, ec);
  if (ec) throw output_error("cannot move the old folder '" + final_ + "' aside: " + ec.message());
  fs::rename(temp_, final_, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, final_, back);
    throw output_error("cannot rename '" + temp_ + "' to '" + final_ + "': " + ec.message() +
                       "; the old folder is left as it was");
  }
  done_ = true;
  fs::remove_all(old, ec);
}

// ---------------------------------------------------------------------------
void write_file(const std::string& path, const std::string& text, const std::string& name) {
  const std::string what = name.empty() ? path : name;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw output_error("cannot write '" + what + "': " + sys_reason(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw output_error("cannot write '" + what + "': " + sys_reason(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw output_error("cannot write '" + what + "': " + sys_reason(errno));
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = temp_name_for(path);
  try {
    write_file(tmp, text, path);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw output_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

}  // namespace frag
