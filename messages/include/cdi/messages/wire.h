#pragma once
/// @file
/// cdi's wire format: every datagram a cdi process publishes is the LCM
/// encoding followed by the authentication trailer of kTrailerBytes
/// (auth.h: sender, session, counter and a keyed BLAKE2b tag over the
/// channel name and everything before the tag). LCM's decoders read only
/// the encoding, so lcm-logger, lcm-spy and the generated Python and Java
/// types see ordinary messages. A cdi receiver (LcmNode) hands its handlers
/// only datagrams that pass the check, and only their encoding; a byte
/// corrupted or forged anywhere is refused and counted, never applied.
/// Publishers outside cdi sign the same way (Python: `cdi_tools.auth`).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cdi::messages {

/// Bytes of the trailer after the LCM encoding (auth.h has the layout).
inline constexpr std::size_t kTrailerBytes = 72;

/// True if `bytes[0, size)` ends in a trailer (its magic and version; the
/// tag is not checked: auth.h's Verifier does that).
/// @param bytes the datagram; not null
/// @param size the number of bytes of `bytes`
/// @returns whether a trailer's magic and version end it
inline bool HasTrailer(const std::uint8_t* bytes, std::size_t size) {
  if (size < kTrailerBytes) return false;
  const std::uint8_t* t = bytes + size - kTrailerBytes;
  return t[0] == 'C' && t[1] == 'D' && t[2] == 'I' && t[3] == 1;
}

/// Encodes `msg` into `out` (which only grows), followed by room for the
/// trailer that LcmNode::PublishBytes (or a Signer) fills.
/// @param msg the LCM message
/// @param out the buffer written: encoding, then kTrailerBytes of room; grows if too small; not
///   null
template <typename T>
void EncodeSealed(const T& msg, std::vector<std::uint8_t>* out) {
  const int size = msg.getEncodedSize();
  const std::size_t total = static_cast<std::size_t>(size) + kTrailerBytes;
  if (out->size() < total) out->resize(total);
  msg.encode(out->data(), 0, size);
}

/// Bytes of the encoding of `msg` with its trailer (after EncodeSealed).
/// @param msg the LCM message
/// @returns its encoding's size plus kTrailerBytes
template <typename T>
std::size_t SealedSize(const T& msg) {
  return static_cast<std::size_t>(msg.getEncodedSize()) + kTrailerBytes;
}

}  // namespace cdi::messages
