// The log checker (messages/log_check.h) on arbitrary bytes as a log file:
// without the cdi trailer checks, with them, and with every tag verified
// against the fuzz key (fuzz_support.h).
#include <cstddef>
#include <cstdint>

#include "cdi/messages/log_check.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cdi::fuzz::MemFile file("cdi-fuzz-log");
  const std::string& path = file.Set(data, size);
  const cdi::messages::LogCheck a = cdi::messages::CheckLogFile(path, true);
  const cdi::messages::LogCheck b = cdi::messages::CheckLogFile(path, false);
  static const std::optional<cdi::messages::KeyRing> keys = cdi::fuzz::Keys();
  const cdi::messages::LogCheck c = cdi::messages::CheckLogFile(path, true, keys);
  const auto n = static_cast<std::int64_t>(size);
  if (a.valid_bytes > n || b.valid_bytes > n || c.valid_bytes > a.valid_bytes) __builtin_trap();
  return 0;
}
