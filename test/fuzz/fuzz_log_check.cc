// The log checker (messages/log_check.h) on arbitrary bytes as a log file,
// with and without the cdi trailer checks.
#include <cstddef>
#include <cstdint>

#include "cdi/messages/log_check.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cdi::fuzz::MemFile file("cdi-fuzz-log");
  const std::string& path = file.Set(data, size);
  const cdi::LogCheck a = cdi::CheckLogFile(path, true);
  const cdi::LogCheck b = cdi::CheckLogFile(path, false);
  if (a.valid_bytes > static_cast<std::int64_t>(size) || b.valid_bytes > static_cast<std::int64_t>(size)) __builtin_trap();
  return 0;
}
