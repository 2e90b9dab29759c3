#pragma once
// Fuzz targets' shared helper: the input as a file the loaders can open by
// path, without touching the disk (a memfd, reached as /proc/self/fd/N).
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cdi/messages/auth.h"

namespace cdi::fuzz {

/// The fuzz targets' bus key: id 1, bytes 0, 1, ..., 31 (make_corpus.py
/// signs the seed datagrams and logs with it, so seeds pass the tag check
/// and mutations of them exercise every refusal).
inline messages::KeyRing Keys() {
  messages::KeyRing k;
  k.current.id = 1;
  for (std::size_t i = 0; i < messages::kKeyBytes; ++i) k.current.bytes[i] = static_cast<std::uint8_t>(i);
  return k;
}

/// CDI_FUZZ_VERBOSE=1: the targets print each refusal (to check that the
/// seeds are accepted: run a target on test/fuzz/corpus/<target>/* alone).
inline bool Verbose() {
  static const bool verbose = std::getenv("CDI_FUZZ_VERBOSE") != nullptr;
  return verbose;
}

class MemFile {
 public:
  /// @param mode the file's permission bits (a key file must be 0600)
  explicit MemFile(const char* name, mode_t mode = 0644) : fd_(memfd_create(name, 0)) {
    if (fd_ < 0 || fchmod(fd_, mode) != 0) std::abort();
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { close(fd_); }
  /// Replaces the content; returns the path.
  const std::string& Set(const std::uint8_t* data, std::size_t size) {
    if (ftruncate(fd_, 0) != 0) std::abort();
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (n <= 0) std::abort();
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  int fd_;
  std::string path_;
};

}  // namespace cdi::fuzz
