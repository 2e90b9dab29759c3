#pragma once
/// @file
/// cdi's wire integrity: every datagram a cdi process publishes is the LCM
/// encoding followed by a 4-byte trailer, the CRC-32 (IEEE 802.3, as zlib's
/// crc32) of the encoding, big-endian. LCM's decoders read only the encoding,
/// so lcm-logger, lcm-spy and the generated Python and Java types see
/// ordinary messages; cdi's receivers accept a datagram only if the trailer
/// matches and the message decodes to exactly the bytes before it. A byte
/// corrupted anywhere is therefore rejected and counted, never applied —
/// LCM itself has no checksum. Publishers outside cdi append the same trailer
/// (Python: `cdi_tools.wire.seal`).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cdi {

inline constexpr std::size_t kTrailerBytes = 4;

/// CRC-32 (reflected polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF).
std::uint32_t Crc32(const std::uint8_t* data, std::size_t size);

/// Appends the trailer to `bytes[0, size)`; `bytes` must hold size + 4.
void Seal(std::uint8_t* bytes, std::size_t size);

/// True if `bytes[0, size)` ends in the trailer of what precedes it.
bool TrailerMatches(const std::uint8_t* bytes, std::size_t size);

/// Encodes `msg` and its trailer into `out` (which only grows).
template <typename T>
void EncodeSealed(const T& msg, std::vector<std::uint8_t>* out) {
  const int size = msg.getEncodedSize();
  const std::size_t total = static_cast<std::size_t>(size) + kTrailerBytes;
  if (out->size() < total) out->resize(total);
  msg.encode(out->data(), 0, size);
  Seal(out->data(), static_cast<std::size_t>(size));
}

/// Bytes of a sealed encoding of `msg` (after EncodeSealed).
template <typename T>
std::size_t SealedSize(const T& msg) {
  return static_cast<std::size_t>(msg.getEncodedSize()) + kTrailerBytes;
}

}  // namespace cdi
