#pragma once
/// @file
/// Checks an LCM log file (the lcm-logger format: per event a sync word
/// 0xEDA1DA01, event number, timestamp [µs], channel and data lengths, the
/// channel name and the data, big-endian) from its first byte to its last,
/// and every event's cdi authentication trailer (auth.h). LCM's own reader stops
/// silently at a truncated event and skips garbage to the next sync word;
/// replaying such a log would look like a complete, shorter run.

#include <cstdint>
#include <optional>
#include <string>

#include "cdi/messages/auth.h"

namespace cdi::messages {

struct LogCheck {
  bool ok = true;                ///< the whole file is whole events, every trailer matches
  std::int64_t events = 0;       ///< whole events before the first damage (all, if ok)
  std::int64_t valid_bytes = 0;  ///< bytes of whole events before the first damage
  std::int64_t file_bytes = 0;
  std::optional<std::int64_t> last_timestamp;  ///< timestamp of the last whole event [µs]; empty: no whole event
  std::string last_channel;                    ///< channel of the last whole event
  std::string problem;  ///< where and what, e.g. "truncated: byte 1234 of 2000 ends inside event 17 ..."
};

/// Walks the log at `path`: whole events, consecutive event numbers (as
/// lcm-logger writes them), timestamps that never go back. `check_trailers`
/// (a log of a cdi run): every event is on a cdi channel with one prefix
/// throughout (or LCM's LCM_SELF_TEST) and ends in an authentication trailer.
/// With `keys` every event's tag is verified too, its sender must be allowed
/// to publish there (`permissions`), and no datagram may appear twice or
/// from an older session of its sender: a flipped byte, an event spliced in
/// from another run or a copied one fails with its byte offset. The format
/// has no header checksum: a flipped bit in a timestamp is found only when it
/// breaks the order.
/// @param path the log file
/// @param check_trailers true for a cdi run's log (one prefix, a trailer on every event)
/// @param keys the run's keys to verify every tag with, or nullopt
/// @param permissions the table senders are checked against (with `keys`)
/// @returns the result; `ok` false with `problem` and the whole part before it
LogCheck CheckLogFile(const std::string& path, bool check_trailers = true,
                      const std::optional<KeyRing>& keys = std::nullopt,
                      const Permissions& permissions = Permissions::Defaults());

}  // namespace cdi::messages
