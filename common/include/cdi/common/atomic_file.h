#pragma once
/// @file
/// The one way cdi writes an output file: into a temporary file beside the
/// target (same directory, so the rename stays on one file system), every
/// write and the close checked, fsync, then rename over the target and fsync
/// of the directory. On any error before the rename the temporary file is
/// removed, the target is untouched and a FileError names the path and the
/// system's reason (strerror). A failed fsync of the directory, after the
/// rename, is a FileError too: the target then holds the new content, whole,
/// but the rename may not survive a system crash. Overwrite rule: an existing target is replaced atomically and
/// the writer says `<tool>: replacing PATH` on stderr.

#include <sys/types.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cdi {

/// An output (or input) file error: what() names the path, the step and the
/// system's reason, e.g. "out.yaml: write: No space left on device".
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The system calls the writer makes, replaceable so that tests inject a
/// failure at each step (the SQLite approach to I/O fault injection). Each
/// has the POSIX signature and sets errno on failure.
struct FileIo {
  int (*open)(const char* path, int flags, mode_t mode);
  ssize_t (*write)(int fd, const void* data, std::size_t size);
  int (*fsync)(int fd);
  int (*close)(int fd);
  int (*rename)(const char* from, const char* to);
};

/// The real system calls.
const FileIo& SystemFileIo();

/// A file written atomically (see the file comment). Not copyable.
class AtomicFile {
 public:
  /// Creates the temporary file beside `path` (O_EXCL, mode 0644 less umask).
  /// @param path the target file
  /// @param tool the program's name for the `replacing PATH` notice ("" = no notice)
  /// @param io the system calls (tests only)
  /// @throws FileError if the temporary file cannot be created (e.g. EACCES)
  explicit AtomicFile(std::string path, std::string tool = "", const FileIo& io = SystemFileIo());
  /// Removes the temporary file unless Commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends bytes (buffered).
  /// @throws FileError on a failed write (ENOSPC, EIO, ...)
  void Write(const void* data, std::size_t size);
  void Write(std::string_view text) { Write(text.data(), text.size()); }
  /// Writes the rest, fsyncs, closes, renames over the target.
  /// @returns true if an existing target was replaced
  /// @throws FileError naming the step that failed; the target is untouched,
  ///         except after a failed fsync of the directory (see the file comment)
  bool Commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }
  /// Bytes written so far.
  std::size_t size() const { return written_ + buffer_.size(); }

 private:
  void Flush();
  [[noreturn]] void Fail(const std::string& step, int error);

  std::string path_, tool_, temp_;
  const FileIo& io_;
  int fd_ = -1;
  bool committed_ = false;
  std::string buffer_;
  std::size_t written_ = 0;
};

/// Writes `text` to `path` with an AtomicFile.
/// @returns true if an existing file was replaced
/// @throws FileError as AtomicFile
bool WriteFileAtomically(const std::string& path, std::string_view text, const std::string& tool = "");

/// A temporary path beside `path` for a file another library writes (liblcm's
/// file provider): "<dir>/.<name>.tmp-<pid>-<n>". Removes nothing.
std::string TemporaryPathBeside(const std::string& path);

/// Completes a file written elsewhere at `temp`: opens it, fsyncs, closes,
/// renames it over `path`, fsyncs the directory; removes `temp` on failure
/// (a failed fsync of the directory comes after the rename, as in Commit).
/// @returns true if an existing file was replaced (after saying so, if `tool` is set)
/// @throws FileError naming the step and the system's reason
bool CommitTemporary(const std::string& temp, const std::string& path, const std::string& tool = "",
                     const FileIo& io = SystemFileIo());

/// True if both paths exist and name the same file (st_dev and st_ino; a
/// hard link or another spelling of the path is the same file).
bool SameFile(const std::string& a, const std::string& b);

/// Throws FileError "OUT: is the same file as the input IN: expected a
/// different output" when SameFile(output, input).
void RefuseSameFile(const std::string& output, const std::string& input);

}  // namespace cdi
