#pragma once
/// @file
/// What every cdi process's main() shares: the LCM options and the
/// top-level error report (a config or start-up error names itself and
/// exits 1), the command line's parse and its numeric checks.
#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdi/common/exit_codes.h"
#include "cdi/common/interrupt.h"

/// cdi::apps::ParseCommandLine in main(): returns from main with its exit
/// code when the command line ends the run (--help, --version,
/// --check-options, a refused command line).
#define CDI_PARSE(app, argc, argv)                                                                    \
  do {                                                                                                \
    if (const std::optional<int> cdi_parse_rc = ::cdi::apps::ParseCommandLine((app), (argc), (argv))) \
      return *cdi_parse_rc;                                                                           \
  } while (false)

namespace cdi::apps {

/// The name of cdi's range validators (Within, IntegerIn): ParseCommandLine
/// refuses to run an app with a numeric option that carries none.
inline constexpr const char* kRangeValidatorName = "cdi-range";

/// The flag every app gets from ParseCommandLine: check the command line
/// (every option's range, the app's checks across options), print
/// "command line ok" and exit 0 without running.
inline constexpr const char* kCheckOptionsFlag = "--check-options";

/// The largest seed an option takes (IntegerIn(0, kMaxSeed, "")): a seed
/// and the seeds counted up from it fit every unsigned 64-bit seed.
inline constexpr long long kMaxSeed = std::numeric_limits<long long>::max();

/// A number as the help and the errors print it (%g).
/// @param v the number
/// @returns its text
inline std::string NumberText(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", v);
  return std::string(b);
}

namespace detail {

/// "[min, max]" and the unit after a space, if any.
inline std::string RangeText(const std::string& min, const std::string& max, const std::string& unit) {
  return "[" + min + ", " + max + "]" + (unit.empty() ? "" : " " + unit);
}

/// The one integer parse of IntegerIn and ParseInteger: a plain decimal
/// literal (an optional '-', digits; no blank, '+', fraction or exponent,
/// as the Python tools' integer_in) in [min, max].
/// @returns the value, or nullopt for anything else
inline std::optional<long long> WholeIntegerIn(const std::string& s, long long min, long long max) {
  if (s.empty() || !(s.front() == '-' || std::isdigit(static_cast<unsigned char>(s.front())) != 0)) {
    return std::nullopt;
  }
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (*end != '\0' || errno != 0 || v < min || v > max) return std::nullopt;
  return v;
}

/// The one finite-number check of Within and ZeroOrWithin: NaN and ±inf
/// never pass, nor leading blanks or trailing characters; with `zero_is_off`
/// 0 passes besides [min, max].
inline CLI::Validator FiniteNumberIn(double min, double max, const std::string& unit, bool zero_is_off) {
  const std::string range = RangeText(NumberText(min), NumberText(max), unit);
  const std::string expected = std::string(zero_is_off ? "0 or " : "") + "a finite number in " + range;
  return CLI::Validator(
      [min, max, zero_is_off, expected](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool in_range = (zero_is_off && v == 0.0) || (v >= min && v <= max);
        if (s.empty() || std::isspace(static_cast<unsigned char>(s.front())) != 0 || *end != '\0' ||
            !std::isfinite(v) || !in_range) {
          return "value '" + s + "': expected " + expected;
        }
        return std::string();
      },
      std::string(zero_is_off ? "0 or in " : "in ") + range, kRangeValidatorName);
}

}  // namespace detail

/// A CLI11 check in the style of the YAML validation (cdi/common/config.h):
/// "--duration: value 'inf': expected a finite number in [0.001, 100000] s".
/// NaN and ±inf never pass (CLI::Range lets NaN through). Every element of a
/// list option is checked. The help shows "in [min, max] unit".
/// @param min smallest value accepted
/// @param max largest value accepted
/// @param unit the option's unit as the help and the error show it ("s",
///   "Hz"; "" for a pure number)
/// @returns the validator, named kRangeValidatorName
inline CLI::Validator Within(double min, double max, const std::string& unit) {
  return detail::FiniteNumberIn(min, max, unit, false);
}

/// Within for an option whose 0 is a documented "off" (its help says what 0
/// means): 0, or a finite number in [min, max]. The help shows
/// "0 or in [min, max] unit".
/// @param min smallest value accepted besides 0 (> 0)
/// @param max largest value accepted
/// @param unit the option's unit ("" for a pure number)
/// @returns the validator, named kRangeValidatorName
inline CLI::Validator ZeroOrWithin(double min, double max, const std::string& unit) {
  return detail::FiniteNumberIn(min, max, unit, true);
}

/// The integer check: a whole decimal integer (no sign on an unsigned
/// option's range, no exponent, no fraction) in [min, max], so that -1 never
/// wraps to an unsigned option's largest value:
/// "--seed: value '-1': expected an integer in [0, 9223372036854775807]".
/// The help shows "in [min, max] unit".
/// @param min smallest value accepted
/// @param max largest value accepted
/// @param unit the option's unit ("samples"; "" for a count or a seed)
/// @returns the validator, named kRangeValidatorName
inline CLI::Validator IntegerIn(long long min, long long max, const std::string& unit) {
  const std::string range = detail::RangeText(std::to_string(min), std::to_string(max), unit);
  return CLI::Validator(
      [min, max, range](std::string& s) -> std::string {
        return detail::WholeIntegerIn(s, min, max) ? std::string()
                                                   : "value '" + s + "': expected an integer in " + range;
      },
      "in " + range, kRangeValidatorName);
}

/// True for an option CLI11 converts to a number (its type name INT, UINT,
/// FLOAT, NUMBER, COMPLEX, ...; a list of them too).
/// @param option the option
/// @returns whether the option's values are numbers
inline bool IsNumericOption(const CLI::Option& option) {
  const std::string full = option.get_type_name();
  const std::string type = full.substr(0, full.find(':'));
  for (const char* t : {"INT", "FLOAT", "NUMBER", "COMPLEX"}) {
    if (type.find(t) != std::string::npos) return true;
  }
  return false;
}

/// The numeric options of `app` that carry no cdi range validator (Within,
/// ZeroOrWithin, IntegerIn), by name: a programming error, refused at
/// start-up by ParseCommandLine.
/// @param app the app, its options (and its subcommands') added
/// @returns the options' names, empty when every numeric option is checked
inline std::vector<std::string> UncheckedNumericOptions(CLI::App& app) {
  std::vector<std::string> names;
  for (CLI::Option* o : app.get_options()) {
    if (!IsNumericOption(*o)) continue;
    try {
      o->get_validator(kRangeValidatorName);
    } catch (const CLI::OptionNotFound&) {
      names.push_back(o->get_name());
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    for (const std::string& n : UncheckedNumericOptions(*sub)) names.push_back(sub->get_name() + " " + n);
  }
  return names;
}

/// CLI11's parse with cdi's rules and exit codes. Refuses to run (exit
/// ExitCode::kError, naming them) an app with a numeric option without a
/// range validator, even for --help; adds kCheckOptionsFlag. --help and
/// --version exit 0; a command line that cannot be parsed or fails an
/// option's check (or a check across options the app does in its
/// app.callback) exits ExitCode::kUsage after CLI11's message; with
/// --check-options a command line that passes prints "command line ok" and
/// exits 0.
/// @param app the app, every option added
/// @param argc main's argc
/// @param argv main's argv
/// @returns the exit code when main must return now, empty to run
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  const std::vector<std::string> unchecked = UncheckedNumericOptions(app);
  if (!unchecked.empty()) {
    std::string names;
    for (const std::string& n : unchecked) names += (names.empty() ? "" : ", ") + n;
    std::fprintf(stderr,
                 "%s: numeric options without a range (cdi::apps::Within or IntegerIn, apps/common/app_main.h): "
                 "%s\n",
                 app.get_name().empty() ? (argc > 0 ? argv[0] : "cdi") : app.get_name().c_str(), names.c_str());
    return common::ToInt(common::ExitCode::kError);
  }
  app.add_flag(kCheckOptionsFlag,
               "check the command line (every option's range, the checks across options), print "
               "\"command line ok\" and exit 0 without running");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : common::ToInt(common::ExitCode::kUsage);
  }
  if (app.count(kCheckOptionsFlag) > 0) {
    std::printf("command line ok\n");
    return 0;
  }
  return std::nullopt;
}

/// Parses a whole decimal integer in [min, max]; throws std::invalid_argument
/// "WHAT: value 'S': expected an integer in [min, max]".
inline long ParseInteger(const std::string& what, const std::string& s, long min, long max) {
  const std::optional<long long> v = detail::WholeIntegerIn(s, min, max);
  if (!v) {
    throw std::invalid_argument(what + ": value '" + s + "': expected an integer in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "]");
  }
  return static_cast<long>(*v);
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
      ->check(IntegerIn(0, 99, ""));
  app.add_flag("--mlockall", o->lock_memory, "lock all current and future memory (mlockall)");
  // -1 on the command line: no value (the option's documented "none").
  auto unless_negative = [](std::optional<int>* target) {
    return [target](int v) { *target = v >= 0 ? std::optional<int>(v) : std::nullopt; };
  };
  app.add_option_function<int>("--cpu", unless_negative(&o->cpu), "pin the process to this CPU (-1 = anywhere)")
      ->check(IntegerIn(-1, 4095, ""));
  app.add_option_function<int>(
         "--cpu-dma-latency", unless_negative(&o->cpu_dma_latency_us),
         "hold this CPU wake-up latency request [us] while running (/dev/cpu_dma_latency; 0 = idle "
         "CPUs poll; -1 = none)")
      ->check(IntegerIn(-1, 2000000000, "us"));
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
