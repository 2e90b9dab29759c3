#pragma once
/// @file
/// The exit codes of every cdi program (C++ apps and cdi-run, mirrored in
/// python/cdi_tools/exit_codes.py), listed in each app's --help.

namespace cdi::common {

/// What a cdi program's exit status means.
enum class ExitCode : int {
  kOk = 0,       ///< done; every output written whole
  kError = 1,    ///< bad input (config, option value, file, identity mismatch) or an I/O error; no output changed
  kNoPeers = 2,  ///< a process's peers or first state did not come within the start-up timeout
  kSafeStateFault = 3,  ///< a fault after the start (silence, a fault plan's kill): the safe state was taken
  kDamagedLog = 4,      ///< a replayed log is truncated or corrupt: the states before the damage were replayed
  kRejected = 5,        ///< the input was read but nothing accepted, or more than the stated fraction rejected
  kCheckFailed = 6,     ///< the job ran, but a result failed its check (cdi-run faults); its report says which
  kNotArmed = 7,       ///< a replay or calibration ran, but a detector was armed on less than the stated fraction of it
  kUsage = 64,         ///< the command line cannot be parsed (unknown option, missing argument)
  kInterrupted = 130,  ///< stopped by SIGINT/SIGTERM (cdi-run)
};

/// The exit status for `code`.
/// @param code what the program's run came to
/// @returns the status to return from main() or pass to std::exit (0 to 130)
/// @throws nothing
constexpr int ToInt(ExitCode code) { return static_cast<int>(code); }

/// The list for --help footers.
/// @returns a static, NUL-terminated text naming every ExitCode and its meaning
/// @throws nothing
inline const char* ExitCodeHelp() {
  return "Exit codes: 0 ok; 1 bad input or I/O error (no output changed); 2 peers or first state not "
         "in time; 3 fault after the start (safe state); 4 damaged replay log; 5 input rejected (nothing "
         "accepted, or more than the stated fraction rejected); 6 a result failed its check; 7 a detector armed on too "
         "little of the input; 64 unusable command line; 130 interrupted. See docs/reference/safety.md.";
}

}  // namespace cdi::common
