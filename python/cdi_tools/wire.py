"""cdi's wire format (messages/include/cdi/messages/wire.h): the LCM
encoding followed by the authentication trailer of cdi_tools.auth. LCM's
decoders ignore the trailer, so logs read as usual."""
from .auth import TRAILER_BYTES, payload  # noqa: F401 (re-exported)
