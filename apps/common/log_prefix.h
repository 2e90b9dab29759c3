#pragma once
/// @file
/// The whole part of a damaged log, for a replay that must read exactly the
/// events before the damage: LCM's file reader skips a damaged stretch to
/// the next sync word and goes on, so a replay of the file itself would also
/// replay what comes after the damage.
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdi/common/interrupt.h"

namespace cdi::apps {

/// A private temporary copy of a log's first bytes, removed when it goes out
/// of scope, or by the interrupt handler (cdi/common/interrupt.h). Not copyable.
class LogPrefixCopy {
 public:
  /// Copies the first `bytes` bytes of `log` to a new file in TMPDIR (or /tmp).
  /// @param log the damaged log
  /// @param bytes the length of its whole part [bytes] (LogCheck::valid_bytes)
  /// @throws std::runtime_error naming the file and the system's reason
  LogPrefixCopy(const std::string& log, std::int64_t bytes) {
    const char* dir = std::getenv("TMPDIR");
    std::string pattern = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/cdi-replay-XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    const int fd = ::mkstemp(name.data());
    if (fd < 0)
      throw std::runtime_error(pattern + ": cannot create the copy of the log's whole part: " + std::strerror(errno));
    ::close(fd);
    path_ = name.data();
    registration_.Reset(path_);  // a signal before the loop removes it too
    std::ifstream in(log, std::ios::binary);
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    std::vector<char> buffer(1 << 20);
    std::int64_t left = bytes;
    while (left > 0 && in) {
      const auto n =
          static_cast<std::streamsize>(std::min<std::int64_t>(left, static_cast<std::int64_t>(buffer.size())));
      in.read(buffer.data(), n);
      out.write(buffer.data(), in.gcount());
      left -= in.gcount();
    }
    out.close();
    if (!out || left != 0) {
      ::unlink(path_.c_str());
      throw std::runtime_error(path_ + ": the copy of " + log + "'s whole part is " + std::to_string(bytes - left) +
                               " of " + std::to_string(bytes) + " bytes (is the disk full, or the log shorter now?)");
    }
  }
  ~LogPrefixCopy() { ::unlink(path_.c_str()); }
  LogPrefixCopy(const LogPrefixCopy&) = delete;
  LogPrefixCopy& operator=(const LogPrefixCopy&) = delete;

  /// The copy's path.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  common::TemporaryRegistration registration_;
};

}  // namespace cdi::apps
