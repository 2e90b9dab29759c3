#include "cdi/messages/log_check.h"

#include <sys/stat.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

#include "cdi/messages/channels.h"
#include "cdi/messages/wire.h"

namespace cdi::messages {

namespace {
constexpr std::uint32_t kSync = 0xEDA1DA01U;
constexpr std::size_t kHeader = 4 + 8 + 8 + 4 + 4;
constexpr std::int64_t kMaxChannel = 1024;  // LCM allows 63; anything far above is damage

/// The counters of one stream (sender, channel, session) a log check has
/// accepted: the highest, and which of the kReplayWindow below it (as the
/// live Verifier keeps them, auth.h). Fixed size: the check's memory grows
/// with the streams of a log, not with its events.
struct StreamWindow {
  std::uint64_t highest = 0;
  std::array<std::uint64_t, kReplayWindow / 64> seen{};  // bit i of word w: highest − 64 w − i was accepted

  /// Records `counter`; false if it was accepted before, or is kReplayWindow
  /// or more below the highest (too old to tell: refused, as a receiver refuses it).
  bool Accept(std::uint64_t counter) {
    if (counter > highest) {
      const std::uint64_t shift = counter - highest;
      if (highest == 0 || shift >= static_cast<std::uint64_t>(kReplayWindow)) {
        seen.fill(0);
      } else {
        const auto words = static_cast<std::size_t>(shift / 64), bits = static_cast<std::size_t>(shift % 64);
        for (std::size_t w = seen.size(); w-- > 0;) {
          std::uint64_t v = w >= words ? seen[w - words] << bits : 0;
          if (bits != 0 && w >= words + 1) v |= seen[w - words - 1] >> (64 - bits);
          seen[w] = v;
        }
      }
      highest = counter;
      seen[0] |= 1;
      return true;
    }
    const std::uint64_t back = highest - counter;
    if (back >= static_cast<std::uint64_t>(kReplayWindow)) return false;
    std::uint64_t& word = seen[static_cast<std::size_t>(back / 64)];
    const std::uint64_t bit = std::uint64_t{1} << (back % 64);
    if ((word & bit) != 0) return false;
    word |= bit;
    return true;
  }
};

std::uint64_t Be(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
/// The prefix of a cdi channel (what precedes its base name), or false if
/// the channel is none of cdi's (channels.h, any per-observer suffix).
bool CdiPrefix(const std::string& channel, std::string* prefix) {
  for (const char* base :
       {channels::kArmState, channels::kArmCommand, channels::kGroundTruth, channels::kObserverStatus,
        channels::kCollisionEvent, channels::kReactionStatus, channels::kHealth, channels::kOperator}) {
    const std::size_t at = channel.rfind(base);
    if (at == std::string::npos) continue;
    const std::size_t end = at + std::char_traits<char>::length(base);
    const bool suffixed = base == channels::kObserverStatus || base == channels::kCollisionEvent;
    if (end == channel.size() || (suffixed && channel[end] == '_')) {
      *prefix = channel.substr(0, at);
      return true;
    }
  }
  return false;
}
}  // namespace

LogCheck CheckLogFile(const std::string& path, bool check_trailers, const std::optional<KeyRing>& keys,
                      const Permissions& permissions) {
  LogCheck c;
  // Streamed: one event in memory at a time (a log of any length, or
  // /dev/zero, in memory bounded by its largest event). With keys, the
  // duplicate check also keeps one fixed-size window per stream (sender,
  // channel, session): a log of any length in memory bounded by its streams.
  std::optional<Verifier> verifier;
  std::map<std::tuple<std::string, std::string, std::uint64_t>, StreamWindow> seen;
  std::map<std::string, std::uint64_t> latest_session;  // per sender
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    c.ok = false;
    c.problem = "cannot open " + path;
    return c;
  }
  struct stat st {};
  const bool sized = ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
  c.file_bytes = sized ? static_cast<std::int64_t>(st.st_size) : -1;
  std::vector<std::uint8_t> event;  // header + channel + data of the event being read
  std::size_t at = 0;
  std::int64_t last_number = -1;
  bool any_authentic = false;  // an event has passed authentication
  std::string log_prefix;      // of the first cdi event
  bool have_prefix = false;
  auto fail = [&](const std::string& what) {
    c.ok = false;
    c.problem = what + " (the " + std::to_string(c.events) + " events before byte " + std::to_string(at) +
                " are whole; last at t = " + std::to_string(c.last_timestamp.value_or(-1)) + " us on '" +
                c.last_channel + "')";
    return c;
  };
  std::uint8_t h[kHeader];
  while (true) {
    f.read(reinterpret_cast<char*>(h), kHeader);
    const auto got = static_cast<std::size_t>(f.gcount());
    if (got == 0) break;
    if (got < kHeader) {
      return fail("truncated: the file ends " + std::to_string(got) + " bytes into the header of event " +
                  std::to_string(c.events));
    }
    if (Be(h, 4) != kSync) return fail("corrupt: no sync word at byte " + std::to_string(at));
    const auto number = static_cast<std::int64_t>(Be(h + 4, 8));
    const auto timestamp = static_cast<std::int64_t>(Be(h + 12, 8));
    const auto channel_len = static_cast<std::int64_t>(static_cast<std::int32_t>(Be(h + 20, 4)));
    const auto data_len = static_cast<std::int64_t>(static_cast<std::int32_t>(Be(h + 24, 4)));
    if (channel_len <= 0 || channel_len > kMaxChannel || data_len < 0) {
      return fail("corrupt: impossible lengths in the header at byte " + std::to_string(at));
    }
    // lcm-logger numbers its events one by one; the launcher's merge too.
    if (last_number >= 0 && (last_number == std::numeric_limits<std::int64_t>::max() || number != last_number + 1)) {
      return fail("corrupt: event number " + std::to_string(number) + " after " + std::to_string(last_number) +
                  " at byte " + std::to_string(at));
    }
    if (c.last_timestamp && timestamp < *c.last_timestamp) {
      // Both are printed: their difference may not fit in 64 bits.
      return fail("corrupt: the timestamp goes back from " + std::to_string(*c.last_timestamp) + " to " +
                  std::to_string(timestamp) + " us at event " + std::to_string(c.events) + " (byte " +
                  std::to_string(at) + ")");
    }
    const auto total = static_cast<std::size_t>(kHeader + static_cast<std::size_t>(channel_len + data_len));
    const std::size_t body = total - kHeader;
    if (sized && total > static_cast<std::size_t>(c.file_bytes) - at) {
      return fail("truncated: the file ends inside event " + std::to_string(c.events) + " (" +
                  std::to_string(static_cast<std::size_t>(c.file_bytes) - at) + " of its " + std::to_string(total) +
                  " bytes)");
    }
    event.resize(body);
    f.read(reinterpret_cast<char*>(event.data()), static_cast<std::streamsize>(body));
    if (static_cast<std::size_t>(f.gcount()) < body) {
      return fail("truncated: the file ends inside event " + std::to_string(c.events) + " (" +
                  std::to_string(kHeader + static_cast<std::size_t>(f.gcount())) + " of its " + std::to_string(total) +
                  " bytes)");
    }
    const std::string channel(reinterpret_cast<const char*>(event.data()), static_cast<std::size_t>(channel_len));
    const std::uint8_t* data = event.data() + channel_len;
    // A cdi log holds cdi's channels (one prefix) and LCM's own self test;
    // the wire trailer covers the data, the names must be known.
    std::string prefix;
    if (check_trailers && channel != "LCM_SELF_TEST") {
      if (!CdiPrefix(channel, &prefix) || (have_prefix && prefix != log_prefix)) {
        return fail("corrupt: event " + std::to_string(c.events) + " at byte " + std::to_string(at) +
                    " is on channel '" + channel + "', not one of cdi's" +
                    (have_prefix ? " with the log's prefix '" + log_prefix + "'" : std::string()));
      }
      if (!have_prefix) {
        log_prefix = prefix;
        have_prefix = true;
        if (keys) verifier.emplace(keys, permissions, log_prefix, false);
      }
    }
    if (check_trailers && channel != "LCM_SELF_TEST" && !HasTrailer(data, static_cast<std::size_t>(data_len))) {
      return fail("corrupt: event " + std::to_string(c.events) + " on '" + channel + "' at byte " + std::to_string(at) +
                  " has no authentication trailer");
    }
    if (verifier && channel != "LCM_SELF_TEST") {
      std::size_t payload = 0;
      TrailerFields t;
      AuthResult r = verifier->Authentic(channel, data, static_cast<std::size_t>(data_len), &t, &payload);
      // Every datagram once: a second one with the same sender, session,
      // counter and channel is a copy. One channel is one traffic class, and
      // the merge of the classes' logs keeps each class's order (receive
      // time, launcher.merge_logs), so a stream's counters arrive as its
      // receivers saw them: in order but for the network's reordering, which
      // the window absorbs as it does live. A counter kReplayWindow or more
      // below its stream's highest is refused as a receiver refuses it.
      // A sender's newer session replaces its older one, as live: a
      // datagram of an earlier incarnation after a later one is spliced in.
      if (r == AuthResult::kAccepted) {
        const auto latest = latest_session.try_emplace(t.sender, t.session).first;
        if (t.session < latest->second) {
          r = AuthResult::kReplay;
        } else {
          latest->second = t.session;
        }
      }
      if (r == AuthResult::kAccepted && (t.counter == 0 || !seen[{t.sender, channel, t.session}].Accept(t.counter))) {
        r = AuthResult::kReplay;
      }
      if (r == AuthResult::kBadMac && !any_authentic) {
        // Not one event authenticates: the key, not the log, is the likelier fault.
        return fail("wrong key: event " + std::to_string(c.events) + " on '" + channel + "' at byte " +
                    std::to_string(at) + ", the first signed one, fails authentication (" + AuthResultName(r) +
                    "): expected the key the log was signed with (a run's <log>.key, or the --key-file its "
                    "writer was given)");
      }
      if (r != AuthResult::kAccepted) {
        return fail("tampered: event " + std::to_string(c.events) + " on '" + channel + "' at byte " +
                    std::to_string(at) + " fails authentication (" + AuthResultName(r) + ")");
      }
      any_authentic = true;
    }
    last_number = number;
    c.last_timestamp = timestamp;
    c.last_channel = channel;
    ++c.events;
    at += total;
    c.valid_bytes = static_cast<std::int64_t>(at);
  }
  if (f.bad()) return fail("read error at byte " + std::to_string(at));
  if (!sized) c.file_bytes = static_cast<std::int64_t>(at);
  return c;
}

}  // namespace cdi::messages
