// cdi-bench-log-check LOG [KEY_FILE]: checks a log whole (messages/log_check.h),
// with KEY_FILE every event's tag and freshness too, and prints its events,
// bytes, wall time and this process's peak RSS. Run by bench/memory_bench.py,
// which makes the logs.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>

#include "cdi/messages/auth.h"
#include "cdi/messages/log_check.h"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: cdi-bench-log-check LOG [KEY_FILE]\n");
    return 64;
  }
  std::optional<cdi::messages::KeyRing> keys;
  try {
    if (argc == 3) keys = cdi::messages::LoadKeyFile(argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-bench-log-check: %s\n", e.what());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const cdi::messages::LogCheck c = cdi::messages::CheckLogFile(argv[1], true, keys);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  std::printf("%s: %s, %lld events, %lld bytes, %.2f s, peak RSS %ld KiB\n", argv[1],
              c.ok ? "whole" : c.problem.c_str(), static_cast<long long>(c.events),
              static_cast<long long>(c.file_bytes), s, u.ru_maxrss);
  return c.ok ? 0 : 1;
}
