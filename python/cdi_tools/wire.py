"""cdi's wire integrity (messages/include/cdi/messages/wire.h): every
datagram is the LCM encoding followed by the big-endian CRC-32 (zlib's) of
that encoding. cdi processes reject anything else; LCM's decoders ignore the
trailer, so logs read as usual."""
import struct
import zlib

TRAILER_BYTES = 4


def seal(encoded):
    """The datagram a cdi process accepts for LCM-encoded bytes."""
    return bytes(encoded) + struct.pack(">I", zlib.crc32(encoded) & 0xFFFFFFFF)


def trailer_matches(data):
    """True if `data` ends in the trailer of what precedes it."""
    if len(data) < TRAILER_BYTES:
        return False
    return struct.unpack(">I", data[-TRAILER_BYTES:])[0] == zlib.crc32(data[:-TRAILER_BYTES]) & 0xFFFFFFFF
