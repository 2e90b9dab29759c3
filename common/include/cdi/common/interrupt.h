#pragma once
/// @file
/// SIGINT and SIGTERM in every cdi program (docs/reference/safety.md,
/// "Interruption"): the program exits ExitCode::kInterrupted (130), says
/// "<program>: interrupted by SIGINT" (or SIGTERM) and leaves no temporary
/// file behind.
///
/// Two phases. Until a program's loop takes over (SetGracefulStop(true), which
/// messages::InstallStopHandler does), a signal is handled at once, inside
/// the handler: every registered temporary file (TemporaryRegistration:
/// AtomicFile's and an LCM file output's) is removed, the line is written and
/// the process ends with _exit(130); only async-signal-safe calls are made.
/// A loop that checks InterruptSignal() stops on its own instead, takes its
/// safe state, unwinds (the destructors remove the temporary files) and
/// reports the interruption from its main().

#include <string>

namespace cdi::common {

/// Installs the SIGINT and SIGTERM handlers (immediate phase unless
/// SetGracefulStop(true) was called). Calling it again keeps the handlers
/// and changes the name when one is given.
/// @param program the name in the report ("cdi-plant"); nullptr keeps the current one; copied (at most 63 bytes)
/// @throws nothing
void InstallInterruptHandler(const char* program);

/// Chooses what a signal does from now on.
/// @param graceful true: only record it (the caller's loop checks InterruptSignal() and stops);
///        false: clean up and exit at once, in the handler
/// @throws nothing
void SetGracefulStop(bool graceful);

/// The signal that interrupted the program.
/// @returns SIGINT or SIGTERM once one arrived (after InstallInterruptHandler), else 0
/// @throws nothing
int InterruptSignal();

/// The name of an interrupting signal.
/// @param signo a signal number
/// @returns "SIGINT", "SIGTERM" or "signal"
/// @throws nothing
const char* SignalName(int signo);

/// The report line of an interruption, as the handler writes it.
/// @param program the program's name
/// @param signo the signal
/// @returns "<program>: interrupted by <signal>"
/// @throws nothing but std::bad_alloc
std::string InterruptedMessage(const std::string& program, int signo);

/// A temporary file the immediate phase removes when a signal arrives.
/// Registers `path` for its lifetime (a fixed table of kMaxTemporaries
/// paths: no allocation in the handler). Not copyable.
class TemporaryRegistration {
 public:
  static constexpr int kMaxTemporaries = 32;
  /// An empty registration (registers nothing).
  TemporaryRegistration() = default;
  /// @param path the temporary file (it may not exist yet); a path of 4096 bytes or more, or a full table,
  ///        registers nothing
  /// @throws nothing
  explicit TemporaryRegistration(const std::string& path);
  /// Unregisters the path (removes nothing).
  ~TemporaryRegistration();
  TemporaryRegistration(const TemporaryRegistration&) = delete;
  TemporaryRegistration& operator=(const TemporaryRegistration&) = delete;
  /// Unregisters the path now (removes nothing); idempotent.
  /// @throws nothing
  void Release();
  /// Registers `path` instead of the current one.
  /// @param path as in the constructor
  /// @throws nothing
  void Reset(const std::string& path);

 private:
  int slot_ = -1;
};

}  // namespace cdi::common
