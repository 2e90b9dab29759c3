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
/// the writer says `<tool>: replacing PATH` on stderr. The replacement keeps the target's permission bits, and
/// its owner and group where the system allows it; a hard link to the old target keeps the old content (the
/// rename gives the path a new file).

#include <sys/types.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cdi/common/interrupt.h"

namespace cdi::common {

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
/// @returns the process-wide table of the POSIX calls (valid for the whole run)
/// @throws nothing
const FileIo& SystemFileIo();

/// A file written atomically (see the file comment). Not copyable.
class AtomicFile {
 public:
  /// Creates the temporary file beside `path` (O_EXCL, mode 0644 less umask).
  /// @param path the target file
  /// @param tool the program's name for the `replacing PATH` notice ("" = no notice)
  /// @param io the system calls (tests only)
  /// @throws FileError if `path` is empty or names an existing non-regular file (a directory, a device), or
  ///         the temporary file cannot be created (e.g. EACCES); nothing is created and the target is untouched
  explicit AtomicFile(std::string path, std::string tool = "", const FileIo& io = SystemFileIo());
  /// Removes the temporary file unless Commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends bytes (buffered; full buffers are written at once).
  /// @param data the first byte to append
  /// @param size the number of bytes at `data` (bytes)
  /// @throws FileError on a failed write (ENOSPC, EIO, ...): the temporary file is removed, the target is
  ///         untouched and every later Write or Commit throws; also on a Write after Commit() or a failure
  void Write(const void* data, std::size_t size);
  /// Appends text (buffered), as Write(data, size).
  /// @param text the bytes to append
  /// @throws FileError as Write(data, size)
  void Write(std::string_view text) { Write(text.data(), text.size()); }
  /// Writes the rest, fsyncs, closes, renames over the target.
  /// @returns true if an existing target was replaced
  /// @throws FileError naming the step that failed (or a second Commit); the target is untouched,
  ///         except after a failed fsync of the directory (see the file comment)
  bool Commit();

  /// The target file, as given to the constructor.
  const std::string& path() const { return path_; }
  /// The temporary file beside the target ("" after a failed write or commit).
  const std::string& temp_path() const { return temp_; }
  /// Bytes appended so far (bytes; written and still buffered).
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
  TemporaryRegistration registration_;  // a signal before Commit removes the temporary file
};

/// Writes `text` to `path` with an AtomicFile.
/// @param path the target file
/// @param text the whole content of the file
/// @param tool the program's name for the `replacing PATH` notice ("" = no notice)
/// @returns true if an existing file was replaced
/// @throws FileError as AtomicFile: the target is untouched and no temporary file is left, except after a
///         failed fsync of the directory (see the file comment)
bool WriteFileAtomically(const std::string& path, std::string_view text, const std::string& tool = "");

/// A temporary path beside `path` for a file another library writes (liblcm's
/// file provider): "<dir>/.<name>.tmp-<pid>-<n>". Creates and removes nothing.
/// @param path the target file
/// @returns a path in the directory of `path`, distinct for every call in this process
/// @throws nothing but std::bad_alloc
std::string TemporaryPathBeside(const std::string& path);

/// Completes a file written elsewhere at `temp`: opens it, fsyncs, closes,
/// renames it over `path`, fsyncs the directory; removes `temp` on failure
/// (a failed fsync of the directory comes after the rename, as in Commit).
/// @param temp the complete file, written and closed by its writer
/// @param path the target file
/// @param tool the program's name for the `replacing PATH` notice ("" = no notice)
/// @param io the system calls (tests only)
/// @returns true if an existing file was replaced (after saying so, if `tool` is set)
/// @throws FileError naming the step and the system's reason; `temp` is removed and the target is
///         untouched, except after a failed fsync of the directory (the target then holds `temp`'s content)
bool CommitTemporary(const std::string& temp, const std::string& path, const std::string& tool = "",
                     const FileIo& io = SystemFileIo());

/// Whether two paths name one file (st_dev and st_ino; a hard link or another
/// spelling of the path is the same file).
/// @param a a path
/// @param b another path
/// @returns true if both paths exist and name the same file; false if either does not exist
/// @throws nothing but std::bad_alloc
bool SameFile(const std::string& a, const std::string& b);

/// Refuses an output that is one of the inputs, before anything is written.
/// @param output the file to be written
/// @param input a file the run reads
/// @throws FileError "OUT: is the same file as the input IN: expected a different output" when
///         SameFile(output, input); nothing is written or removed
void RefuseSameFile(const std::string& output, const std::string& input);

}  // namespace cdi::common
