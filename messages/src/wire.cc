#include "cdi/messages/wire.h"

#include <array>

namespace cdi {

namespace {
std::array<std::uint32_t, 256> MakeTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
const std::array<std::uint32_t, 256> kTable = MakeTable();
}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < size; ++i) c = kTable[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

void Seal(std::uint8_t* bytes, std::size_t size) {
  const std::uint32_t c = Crc32(bytes, size);
  bytes[size] = static_cast<std::uint8_t>(c >> 24);
  bytes[size + 1] = static_cast<std::uint8_t>(c >> 16);
  bytes[size + 2] = static_cast<std::uint8_t>(c >> 8);
  bytes[size + 3] = static_cast<std::uint8_t>(c);
}

bool TrailerMatches(const std::uint8_t* bytes, std::size_t size) {
  if (size < kTrailerBytes) return false;
  const std::size_t n = size - kTrailerBytes;
  const std::uint32_t c = Crc32(bytes, n);
  return bytes[n] == static_cast<std::uint8_t>(c >> 24) && bytes[n + 1] == static_cast<std::uint8_t>(c >> 16) &&
         bytes[n + 2] == static_cast<std::uint8_t>(c >> 8) && bytes[n + 3] == static_cast<std::uint8_t>(c);
}

}  // namespace cdi
