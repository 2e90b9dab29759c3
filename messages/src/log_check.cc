#include "cdi/messages/log_check.h"

#include <fstream>
#include <vector>

#include "cdi/messages/channels.h"
#include "cdi/messages/wire.h"

namespace cdi {

namespace {
constexpr std::uint32_t kSync = 0xEDA1DA01U;
constexpr std::size_t kHeader = 4 + 8 + 8 + 4 + 4;
constexpr std::int64_t kMaxChannel = 1024;  // LCM allows 63; anything far above is damage

std::uint64_t Be(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
/// A channel cdi publishes (any prefix, any per-observer suffix); other
/// channels in a log — LCM's own LCM_SELF_TEST, a user's — carry no trailer.
bool IsCdiChannel(const std::string& channel) {
  for (const char* base : {channels::kArmState, channels::kArmCommand, channels::kGroundTruth,
                           channels::kObserverStatus, channels::kCollisionEvent, channels::kReactionStatus,
                           channels::kHealth, channels::kOperator}) {
    if (channel.find(base) != std::string::npos) return true;
  }
  return false;
}
}  // namespace

LogCheck CheckLogFile(const std::string& path, bool check_trailers) {
  LogCheck c;
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    c.ok = false;
    c.problem = "cannot open " + path;
    return c;
  }
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  c.file_bytes = static_cast<std::int64_t>(bytes.size());
  std::size_t at = 0;
  std::int64_t last_number = -1;
  auto fail = [&](const std::string& what) {
    c.ok = false;
    c.problem = what + " (the " + std::to_string(c.events) + " events before byte " + std::to_string(at) +
                " are whole; last at t = " + std::to_string(c.last_timestamp) + " us on '" + c.last_channel + "')";
    return c;
  };
  while (at < bytes.size()) {
    const std::size_t left = bytes.size() - at;
    if (left < kHeader) {
      return fail("truncated: the file ends " + std::to_string(left) + " bytes into the header of event " +
                  std::to_string(c.events));
    }
    const std::uint8_t* h = bytes.data() + at;
    if (Be(h, 4) != kSync) return fail("corrupt: no sync word at byte " + std::to_string(at));
    const auto number = static_cast<std::int64_t>(Be(h + 4, 8));
    const auto timestamp = static_cast<std::int64_t>(Be(h + 12, 8));
    const auto channel_len = static_cast<std::int64_t>(static_cast<std::int32_t>(Be(h + 20, 4)));
    const auto data_len = static_cast<std::int64_t>(static_cast<std::int32_t>(Be(h + 24, 4)));
    if (channel_len <= 0 || channel_len > kMaxChannel || data_len < 0) {
      return fail("corrupt: impossible lengths in the header at byte " + std::to_string(at));
    }
    if (number <= last_number) return fail("corrupt: event number goes backwards at byte " + std::to_string(at));
    const auto total = static_cast<std::size_t>(kHeader + static_cast<std::size_t>(channel_len + data_len));
    if (total > left) {
      return fail("truncated: the file ends inside event " + std::to_string(c.events) + " (" +
                  std::to_string(left) + " of its " + std::to_string(total) + " bytes)");
    }
    const std::string channel(reinterpret_cast<const char*>(h + kHeader), static_cast<std::size_t>(channel_len));
    const std::uint8_t* data = h + kHeader + channel_len;
    if (check_trailers && IsCdiChannel(channel) && !TrailerMatches(data, static_cast<std::size_t>(data_len))) {
      return fail("corrupt: event " + std::to_string(c.events) + " on '" + channel + "' at byte " +
                  std::to_string(at) + " fails its checksum");
    }
    last_number = number;
    c.last_timestamp = timestamp;
    c.last_channel = channel;
    ++c.events;
    at += total;
    c.valid_bytes = static_cast<std::int64_t>(at);
  }
  return c;
}

}  // namespace cdi
