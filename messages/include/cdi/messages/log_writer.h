#pragma once
/// @file
/// Writes an LCM log (the lcm-logger format, log_check.h) event by event
/// through the atomic writer (cdi/common/atomic_file.h): memory independent
/// of the log's length, every write checked, and the target replaced only
/// by a whole log.

#include <cstdint>
#include <string>

#include "cdi/common/atomic_file.h"

namespace cdi::messages {

class LogWriter {
 public:
  /// @param path the log to write (created beside it as a temporary file)
  /// @param tool the program's name for the `replacing PATH` notice
  /// @throws FileError if the temporary file cannot be created
  explicit LogWriter(const std::string& path, const std::string& tool = "");

  /// Appends one event, numbered in order from 0.
  /// @param timestamp [µs]
  /// @throws FileError on a failed write
  /// @param channel the event's channel name
  /// @param data the event's bytes; not null
  /// @param size the number of bytes of `data`
  void Write(const std::string& channel, std::int64_t timestamp, const std::uint8_t* data, std::size_t size);
  /// Completes the log (fsync, rename).
  /// @returns true if an existing file was replaced
  /// @throws FileError naming the failed step; the target is then untouched
  bool Commit() { return file_.Commit(); }

  /// Events written so far.
  std::int64_t events() const { return events_; }

 private:
  common::AtomicFile file_;
  std::int64_t events_ = 0;
};

}  // namespace cdi::messages
