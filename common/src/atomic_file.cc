#include "cdi/common/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace cdi::common {
namespace {

constexpr std::size_t kBufferBytes = 1 << 16;

int SysOpen(const char* path, int flags, mode_t mode) { return ::open(path, flags, mode); }
ssize_t SysWrite(int fd, const void* data, std::size_t size) { return ::write(fd, data, size); }
int SysFsync(int fd) { return ::fsync(fd); }
int SysClose(int fd) { return ::close(fd); }
int SysRename(const char* from, const char* to) { return ::rename(from, to); }

std::string Directory(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string Reason(int error) { return std::strerror(error); }

// The target may be absent or a regular file; replacing a device, a
// directory or a FIFO by a rename would destroy it.
void CheckTarget(const std::string& path) {
  if (path.empty()) throw FileError("output path is empty: expected a file name");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw FileError(path + ": not a regular file (" +
                    std::string(S_ISDIR(st.st_mode)   ? "a directory"
                                : S_ISCHR(st.st_mode) ? "a character device"
                                : S_ISBLK(st.st_mode) ? "a block device"
                                                      : "a special file") +
                    "): expected a regular file to write or replace");
  }
}

// An existing target's permission bits carry over to its replacement, and
// its owner and group where the system allows it (root, or a group the
// writer is in): replacing a file never widens who may read it. Returns 0 or
// the errno of a failed fchmod.
int KeepModeOf(const std::string& path, int fd) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return 0;
  if (::fchown(fd, st.st_uid, st.st_gid) != 0) {
    (void)!::fchown(fd, static_cast<uid_t>(-1), st.st_gid);  // the group alone, where the owner cannot be given
  }
  return ::fchmod(fd, st.st_mode & 07777) == 0 ? 0 : errno;
}

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// Makes the rename itself durable (through `io`, so that tests inject a
// failure here too). It runs after the rename: the target already holds the
// new content, and a failure means only that the rename may not survive a
// crash of the system (after one, the target is the old file or the new
// one, whole). Some file systems cannot fsync a directory (EINVAL, EROFS):
// nothing more can be done there.
void SyncDirectory(const std::string& path, const FileIo& io) {
  const std::string dir = Directory(path);
  const int fd = io.open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC, 0);
  if (fd < 0) return;  // the rename is done; an unreadable directory cannot be synced
  const int rc = io.fsync(fd);
  const int error = errno;
  io.close(fd);
  if (rc != 0 && error != EINVAL && error != EROFS) {
    throw FileError(path + ": fsync of the directory " + dir + " after the rename: " + Reason(error) +
                    " (the file holds the new content; the rename may not survive a system crash)");
  }
}

void Announce(const std::string& tool, const std::string& path) {
  if (!tool.empty()) std::fprintf(stderr, "%s: replacing %s\n", tool.c_str(), path.c_str());
}

}  // namespace

const FileIo& SystemFileIo() {
  static const FileIo io{SysOpen, SysWrite, SysFsync, SysClose, SysRename};
  return io;
}

std::string TemporaryPathBeside(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  return dir + "." + name + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

AtomicFile::AtomicFile(std::string path, std::string tool, const FileIo& io)
    : path_(std::move(path)), tool_(std::move(tool)), io_(io) {
  CheckTarget(path_);
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    temp_ = TemporaryPathBeside(path_);
    fd_ = io_.open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) {
      const int error = errno;
      throw FileError(path_ + ": cannot create the temporary file " + temp_ + ": " + Reason(error) + " (" +
                      (Exists(path_) ? "the existing file is untouched" : "nothing written") + ")");
    }
  }
  if (fd_ < 0) throw FileError(path_ + ": cannot create a temporary file beside it: " + Reason(EEXIST));
  registration_.Reset(temp_);
  // The target's mode before the first byte is written (and again at
  // Commit, for a target that changed meanwhile).
  if (const int error = KeepModeOf(path_, fd_); error != 0) Fail("keeping the mode of the file it replaces", error);
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (fd_ >= 0) io_.close(fd_);
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::Fail(const std::string& step, int error) {
  if (fd_ >= 0) io_.close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  registration_.Release();
  temp_.clear();
  throw FileError(path_ + ": " + step + ": " + Reason(error) + " (" +
                  (Exists(path_) ? "the existing file is untouched" : "nothing written") + ")");
}

void AtomicFile::Flush() {
  const char* p = buffer_.data();
  std::size_t left = buffer_.size();
  while (left > 0) {
    const ssize_t n = io_.write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) Fail("write", n < 0 ? errno : ENOSPC);
    p += n;
    left -= static_cast<std::size_t>(n);
    written_ += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void AtomicFile::Write(const void* data, std::size_t size) {
  if (committed_ || fd_ < 0) throw FileError(path_ + ": write after the file was completed or failed");
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const std::size_t take = std::min(size, kBufferBytes - buffer_.size());
    buffer_.append(p, take);
    p += take;
    size -= take;
    if (buffer_.size() == kBufferBytes) Flush();
  }
}

bool AtomicFile::Commit() {
  if (committed_ || fd_ < 0) throw FileError(path_ + ": commit after the file was completed or failed");
  Flush();
  if (const int error = KeepModeOf(path_, fd_); error != 0) Fail("keeping the mode of the file it replaces", error);
  if (io_.fsync(fd_) != 0) Fail("fsync", errno);
  const int fd = fd_;
  fd_ = -1;
  if (io_.close(fd) != 0) Fail("close", errno);
  CheckTarget(path_);  // nothing replaced a regular file by a device meanwhile
  const bool replaced = Exists(path_);
  if (io_.rename(temp_.c_str(), path_.c_str()) != 0) Fail("rename of " + temp_, errno);
  committed_ = true;
  registration_.Release();
  if (replaced) Announce(tool_, path_);
  SyncDirectory(path_, io_);
  return replaced;
}

bool WriteFileAtomically(const std::string& path, std::string_view text, const std::string& tool) {
  AtomicFile f(path, tool);
  f.Write(text);
  return f.Commit();
}

bool CommitTemporary(const std::string& temp, const std::string& path, const std::string& tool, const FileIo& io) {
  auto fail = [&](const std::string& step, int error, int fd) {
    if (fd >= 0) io.close(fd);
    ::unlink(temp.c_str());
    throw FileError(path + ": " + step + " of " + temp + ": " + Reason(error) + " (" +
                    (Exists(path) ? "the existing file is untouched" : "nothing written") + ")");
  };
  CheckTarget(path);
  const int fd = io.open(temp.c_str(), O_RDONLY | O_CLOEXEC, 0);
  if (fd < 0) fail("open", errno, -1);
  if (const int error = KeepModeOf(path, fd); error != 0) fail("keeping the mode of the file it replaces", error, fd);
  if (io.fsync(fd) != 0) fail("fsync", errno, fd);
  if (io.close(fd) != 0) fail("close", errno, -1);
  const bool replaced = Exists(path);
  if (io.rename(temp.c_str(), path.c_str()) != 0) fail("rename", errno, -1);
  if (replaced) Announce(tool, path);
  SyncDirectory(path, io);
  return replaced;
}

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void RefuseSameFile(const std::string& output, const std::string& input) {
  if (SameFile(output, input)) {
    throw FileError(output + ": is the same file as the input " + input +
                    ": expected a different output (writing it would destroy the input)");
  }
}

}  // namespace cdi::common
