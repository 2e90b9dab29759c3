#pragma once
/// @file
/// What every cdi process's main() shares: the LCM options and the
/// top-level error report (a config or start-up error names itself and
/// exits 1).
#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "cdi/common/exit_codes.h"
#include "cdi/common/interrupt.h"

/// CLI11_PARSE with cdi's exit codes: --help and --version exit 0, a
/// command line that cannot be parsed or fails an option's check exits
/// ExitCode::kUsage after CLI11's message.
#define CDI_PARSE(app, argc, argv)                                                          \
  do {                                                                                      \
    try {                                                                                   \
      (app).parse((argc), (argv));                                                          \
    } catch (const CLI::ParseError& cdi_parse_error) {                                      \
      const int cdi_parse_rc = (app).exit(cdi_parse_error);                                 \
      return cdi_parse_rc == 0 ? 0 : ::cdi::common::ToInt(::cdi::common::ExitCode::kUsage); \
    }                                                                                       \
  } while (false)

namespace cdi::apps {

/// A CLI11 check in the style of the YAML validation (cdi/common/config.h):
/// "--duration: value 'inf': expected a finite number in [0, 100000]".
/// Every element of a list option is checked.
inline CLI::Validator Within(double min, double max) {
  auto text = [](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%g", v);
    return std::string(b);
  };
  const std::string range = "[" + text(min) + ", " + text(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v) || v < min || v > max) {
          return "value '" + s + "': expected a finite number in " + range;
        }
        return std::string();
      },
      "in " + range);
}

/// Parses a whole decimal integer in [min, max]; throws std::invalid_argument
/// "WHAT: value 'S': expected an integer in [min, max]".
inline long ParseInteger(const std::string& what, const std::string& s, long min, long max) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno != 0 || v < min || v > max) {
    throw std::invalid_argument(what + ": value '" + s + "': expected an integer in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]");
  }
  return v;
}

/// --lcm-url, --prefix, --traffic and --faults.
inline void AddLcmOptions(CLI::App& app, std::string* url, std::string* prefix, std::string* faults,
                          std::string* traffic) {
  app.add_option("--lcm-url", *url, "LCM URL")->capture_default_str();
  app.add_option("--prefix", *prefix, "channel prefix")->capture_default_str();
  app.add_option("--traffic", *traffic,
                 "by-need: each traffic class on its own port (URL port + offset, channels.h), so this "
                 "process receives only what it subscribes to; shared: every channel on the URL's port")
      ->check(CLI::IsMember({"by-need", "shared"}))
      ->capture_default_str();
  app.add_option("--faults", *faults,
                 "fault plan YAML: the network faults this process suffers on what it receives "
                 "(faults/include/cdi/faults/fault_plan.h)")
      ->check(CLI::ExistingFile);
}

/// Real-time scheduling options of a process (all off by default).
struct RealtimeOptions {
  int fifo_priority = 0;     ///< SCHED_FIFO priority 1–99, 0 = the normal scheduler
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE): no page faults in the loop
  std::optional<int> cpu;    ///< pin to this CPU; empty: anywhere (--cpu -1)
  /// PM QoS CPU wake-up latency request [µs] held while the process lives
  /// (/dev/cpu_dma_latency, as cyclictest does); empty: no request
  /// (--cpu-dma-latency -1). 0 keeps
  /// idle CPUs polling instead of halting, so waking a peer on another CPU
  /// needs no inter-processor interrupt (cdi-run bench-distributed measures
  /// what a halted vCPU costs the waker).
  std::optional<int> cpu_dma_latency_us;
};

inline void AddRealtimeOptions(CLI::App& app, RealtimeOptions* o) {
  app.add_option("--rt-priority", o->fifo_priority, "SCHED_FIFO priority (1-99; 0 = normal scheduling)")
      ->check(CLI::Range(0, 99));
  app.add_flag("--mlockall", o->lock_memory, "lock all current and future memory (mlockall)");
  // -1 on the command line: no value (the option's documented "none").
  auto unless_negative = [](std::optional<int>* target) {
    return [target](int v) { *target = v >= 0 ? std::optional<int>(v) : std::nullopt; };
  };
  app.add_option_function<int>("--cpu", unless_negative(&o->cpu), "pin the process to this CPU (-1 = anywhere)")
      ->check(CLI::Range(-1, 4095));
  app.add_option_function<int>(
         "--cpu-dma-latency", unless_negative(&o->cpu_dma_latency_us),
         "hold this CPU wake-up latency request [us] while running (/dev/cpu_dma_latency; 0 = idle "
         "CPUs poll; -1 = none)")
      ->check(CLI::Range(-1, 2000000000));
}

/// Applies the options to the calling process (before its threads start);
/// throws std::runtime_error naming the option and the system's reason
/// (e.g. SCHED_FIFO needs CAP_SYS_NICE).
inline void ApplyRealtimeOptions(const RealtimeOptions& o) {
  auto fail = [](const std::string& what) { throw std::runtime_error(what + ": " + std::strerror(errno)); };
  if (o.cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(*o.cpu), &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) fail("--cpu " + std::to_string(*o.cpu));
  }
  if (o.cpu_dma_latency_us) {
    // The request lasts while the descriptor is open: it is deliberately
    // never closed, and the kernel drops it when the process ends, however.
    const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    if (fd < 0) fail("--cpu-dma-latency: /dev/cpu_dma_latency");
    const std::int32_t us = *o.cpu_dma_latency_us;
    if (write(fd, &us, sizeof(us)) != static_cast<ssize_t>(sizeof(us))) {
      fail("--cpu-dma-latency " + std::to_string(us));
    }
  }
  if (o.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) fail("--mlockall");
  if (o.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = o.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) fail("--rt-priority " + std::to_string(o.fifo_priority));
  }
}

/// Runs body() and turns an exception into "<name>: <what>" and exit code 1
/// (ExitCode::kError). SIGINT and SIGTERM (cdi/common/interrupt.h) end the
/// program with "<name>: interrupted by SIGINT" and ExitCode::kInterrupted:
/// at once while body() has not handed them to its loop, else once body()
/// returns or throws, whatever it returned.
template <typename Body>
int RunMain(const char* name, Body&& body) {
  common::InstallInterruptHandler(name);
  int rc = common::ToInt(common::ExitCode::kError);
  try {
    rc = body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
  }
  if (const int signo = common::InterruptSignal(); signo != 0) {
    std::fprintf(stderr, "%s\n", common::InterruptedMessage(name, signo).c_str());
    return common::ToInt(common::ExitCode::kInterrupted);
  }
  return rc;
}

}  // namespace cdi::apps
