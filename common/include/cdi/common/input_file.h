#pragma once
/// @file
/// The one check every reader of an input file makes before it opens it:
/// the path must name a regular file. Opening a FIFO blocks until a writer
/// comes (and then reads for as long as it writes), a device such as
/// /dev/zero has no end, a directory is no file: each is refused by its type,
/// from stat(2), without opening it, and the error names the path, what it is
/// and what was expected, e.g.
///   rec.csv: not a regular file (a FIFO): expected a regular file (a CSV recording)

#include <stdexcept>
#include <string>

namespace cdi::common {

/// An input path that names something other than a regular file.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Refuses `path` unless it is a regular file (symbolic links followed),
/// without opening it. A path that does not exist passes: the caller's open
/// reports it in its own words ("cannot open").
/// @param path the input file
/// @param what what the file should hold, for the message (e.g. "a CSV recording")
/// @throws InputFileError "<path>: not a regular file (<kind>): expected a regular file (<what>)"
void RequireRegularFile(const std::string& path, const std::string& what);

}  // namespace cdi::common
