#pragma once
/// @file
/// An LCM file:// output URL (`file:///replay.lcm?mode=w`) written the one
/// way cdi writes outputs (cdi/common/atomic_file.h): liblcm writes into a
/// temporary file beside the target; at the end the file is checked whole
/// (every event the process published is in it, messages/log_check.h),
/// fsynced and renamed over the target. A run that fails, or a write that
/// liblcm lost (a full disk: its buffered writes fail unseen at close), leaves
/// the target untouched. The output may not be the same file as the input
/// or any other file the run reads.
#include <unistd.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdi/common/atomic_file.h"
#include "cdi/common/interrupt.h"
#include "cdi/messages/log_check.h"

namespace cdi::apps {

/// The file path of an LCM file:// URL.
/// @param url an LCM URL, e.g. `file:///replay.lcm?mode=w`
/// @returns the path between `file://` and `?` ("" for another provider)
/// @throws nothing but std::bad_alloc
inline std::string FileUrlPath(const std::string& url) {
  if (url.rfind("file://", 0) != 0) return "";
  return url.substr(7, url.find('?') == std::string::npos ? std::string::npos : url.find('?') - 7);
}

/// The key file of the run that wrote the log at `log_path`: `<log_path>.key`
/// beside it (cdi-run's convention, python/cdi_tools/auth.py run_key_path).
/// @param log_path an LCM log file
/// @returns `log_path` + ".key"
/// @throws nothing but std::bad_alloc
inline std::string RunKeyPath(const std::string& log_path) { return log_path + ".key"; }

/// Whether an LCM URL writes a file.
/// @param url an LCM URL
/// @returns true for a file:// URL that opens the file for writing (mode=w or mode=a)
/// @throws nothing
inline bool IsFileWriteUrl(const std::string& url) {
  if (url.rfind("file://", 0) != 0) return false;
  const std::size_t q = url.find('?');
  return q != std::string::npos &&
         (url.find("mode=w", q) != std::string::npos || url.find("mode=a", q) != std::string::npos);
}

/// A process's LCM output URL, redirected to a temporary file beside its target
/// when it is a file:// URL with mode=w (see the file comment). Not copyable.
class FileUrlOutput {
 public:
  /// Checks the output against the inputs and redirects it to a temporary file.
  /// @param url the process's --lcm-url (any provider; only file:// with mode=w is redirected)
  /// @param input_url the URL it reads from ("" = none)
  /// @param tool the program's name for the `replacing PATH` notice
  /// @param inputs the other files the run reads (configs, thresholds, key file; "" entries are skipped)
  /// @throws FileError if the output is the input file, the input's run key (RunKeyPath) or one of `inputs`, has
  /// mode=a, is not a regular
  ///         file or its directory is not writable; nothing is created and the target is untouched
  FileUrlOutput(const std::string& url, const std::string& input_url, std::string tool,
                const std::vector<std::string>& inputs = {})
      : url_(url), tool_(std::move(tool)) {
    if (!IsFileWriteUrl(url)) return;
    target_ = FileUrlPath(url);
    const std::string input = FileUrlPath(input_url);
    if (!input.empty()) {
      common::RefuseSameFile(target_, input);
      common::RefuseSameFile(target_, RunKeyPath(input));  // read or not, it is the input's key
    }
    for (const std::string& in : inputs) {
      if (!in.empty()) common::RefuseSameFile(target_, in);
    }
    if (url.find("mode=a") != std::string::npos) {
      throw common::FileError(target_ +
                              ": mode=a appends to a log in place: expected mode=w (a new log, replaced whole)");
    }
    common::AtomicFile probe(target_);  // refuses a device or a directory, and an unwritable directory, now
    temp_ = common::TemporaryPathBeside(target_);
    registration_.Reset(temp_);  // a signal before the loop takes over removes it (cdi/common/interrupt.h)
    url_ = "file://" + temp_ + url.substr(url.find('?'));
  }
  /// Removes the temporary file unless Commit() completed it; the target is untouched.
  ~FileUrlOutput() {
    if (!temp_.empty() && !committed_) ::unlink(temp_.c_str());
  }
  FileUrlOutput(const FileUrlOutput&) = delete;
  FileUrlOutput& operator=(const FileUrlOutput&) = delete;

  /// The URL to give LCM (the temporary file's, or the original).
  const std::string& url() const { return url_; }
  /// True for a file:// output written beside its target.
  bool active() const { return !temp_.empty(); }
  /// The target file ("" unless active()).
  const std::string& target() const { return target_; }

  /// After a run that failed: removes the temporary file; the target is untouched.
  /// @throws nothing
  void Discard() {
    if (temp_.empty() || committed_) return;
    ::unlink(temp_.c_str());
    registration_.Release();
    committed_ = true;
  }

  /// After liblcm closed the file: checks it holds exactly `published`
  /// whole events, then completes it (CommitTemporary). Does nothing unless active().
  /// @param published the events the process published (count)
  /// @param publish_failures the publishes LCM refused (count; any makes the log incomplete)
  /// @throws FileError naming the target and what is missing, or as CommitTemporary; the temporary file
  ///         is removed and the target is untouched, except after a failed fsync of the directory
  void Commit(std::int64_t published, std::int64_t publish_failures) {
    if (temp_.empty()) return;
    const messages::LogCheck c = messages::CheckLogFile(temp_, false);
    if (!c.ok || c.events != published || publish_failures != 0) {
      ::unlink(temp_.c_str());
      registration_.Release();
      committed_ = true;
      throw common::FileError(target_ + ": the log is incomplete (" + std::to_string(c.events) + " whole events of " +
                              std::to_string(published + publish_failures) + " published" +
                              (publish_failures ? ", " + std::to_string(publish_failures) + " refused by LCM" : "") +
                              (c.ok ? "" : "; " + c.problem) +
                              "; is the disk full?): nothing written, the existing file is untouched");
    }
    committed_ = true;
    common::CommitTemporary(temp_, target_, tool_);
    registration_.Release();
  }

 private:
  std::string url_, tool_, target_, temp_;
  bool committed_ = false;
  common::TemporaryRegistration registration_;
};

}  // namespace cdi::apps
