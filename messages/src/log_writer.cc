#include "cdi/messages/log_writer.h"

#include <stdexcept>

namespace cdi::messages {
namespace {
void PutBe(std::uint64_t v, int n, std::uint8_t* out) {
  for (int i = n - 1; i >= 0; --i) {
    out[i] = static_cast<std::uint8_t>(v & 0xFFU);
    v >>= 8;
  }
}
}  // namespace

LogWriter::LogWriter(const std::string& path, const std::string& tool) : file_(path, tool) {}

void LogWriter::Write(const std::string& channel, std::int64_t timestamp, const std::uint8_t* data, std::size_t size) {
  if (channel.empty() || channel.size() > 1024 || size > 0x7FFFFFFFU) {
    throw std::invalid_argument(file_.path() + ": event on '" + channel + "' of " + std::to_string(size) +
                                " bytes: expected a channel name of 1..1024 bytes and data below 2 GiB");
  }
  std::uint8_t h[28];
  PutBe(0xEDA1DA01U, 4, h);
  PutBe(static_cast<std::uint64_t>(events_), 8, h + 4);
  PutBe(static_cast<std::uint64_t>(timestamp), 8, h + 12);
  PutBe(channel.size(), 4, h + 20);
  PutBe(size, 4, h + 24);
  file_.Write(h, sizeof(h));
  file_.Write(channel.data(), channel.size());
  file_.Write(data, size);
  ++events_;
}

}  // namespace cdi::messages
