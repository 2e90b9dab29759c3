"""Where things are: repository, build tree, binaries, generated types."""

import os
import re
import sys
import sysconfig
from typing import Any, Optional

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("CDI_BUILD_DIR", os.path.join(REPO, "build"))
LCMTYPES_PY = os.path.join(BUILD, "lcmtypes", "python")
if LCMTYPES_PY not in sys.path:
    sys.path.insert(0, LCMTYPES_PY)


def version() -> str:
    """The project version: project(cdi VERSION ...) in the top CMakeLists.txt."""
    with open(os.path.join(REPO, "CMakeLists.txt")) as f:
        m = re.search(r"project\(cdi VERSION ([0-9.]+)", f.read())
    if not m:
        raise RuntimeError("no project(cdi VERSION ...) in CMakeLists.txt")
    return m.group(1)


def app(name: str) -> str:
    """Path of a built cdi executable (build/apps/NAME)."""
    path = os.path.join(BUILD, "apps", name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{path} is not built; run scripts/build.sh")
    return path


def lcm_tool(name: str) -> str:
    """The real LCM binary shipped in the wheel (not its Python wrapper,
    which does not forward signals to the child)."""
    path = os.path.join(sysconfig.get_paths()["purelib"], "bin", name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{path} missing: the lcm wheel is not installed in this venv")
    return path


CHANNELS_HEADER = os.path.join(REPO, "messages", "include", "cdi", "messages", "channels.h")


def _from_channels_header(pattern: str, what: str) -> list[Any]:
    """All matches of `pattern` in channels.h, the single place channel names
    and the default URL are defined; none is an error naming `what`."""
    with open(CHANNELS_HEADER) as f:
        found = re.findall(pattern, f.read())
    if not found:
        raise RuntimeError(f"could not read {what} from {CHANNELS_HEADER}")
    return found


def channel_names() -> list[str]:
    return _from_channels_header(r'inline constexpr char k\w+\[\] = "(\w+)";', "channel names")


def default_lcm_url(port: Optional[int] = None) -> str:
    """cdi's default LCM URL (kDefaultUrl), optionally on another port (the
    tests give each run its own)."""
    url = _from_channels_header(r'inline constexpr char kDefaultUrl\[\] = "([^"]+)";', "kDefaultUrl")[0]
    if port is not None:
        url = re.sub(r":\d+\?", f":{int(port)}?", url, count=1)
    return url


def config(relative: str) -> str:
    return os.path.join(REPO, relative)


def channel_ports() -> dict[str, int]:
    """{base channel name: port offset} (channels.h, kChannelPorts)."""
    with open(CHANNELS_HEADER) as f:
        text = f.read()
    offsets = {k: int(v) for k, v in re.findall(r"inline constexpr int (kPort\w+) = (\d+);", text)}
    names = dict(re.findall(r'inline constexpr char (k\w+)\[\] = "(\w+)";', text))
    pairs = re.findall(r"\{(k\w+), (kPort\w+)\}", text)
    if not pairs:
        raise RuntimeError(f"could not read kChannelPorts from {CHANNELS_HEADER}")
    return {names[n]: offsets[o] for n, o in pairs}


def traffic_classes() -> list[int]:
    """The port offsets in use, admin (0, the URL's own port) first."""
    return sorted(set(channel_ports().values()))


def class_url(url: str, offset: int) -> str:
    """`url` with its port moved by `offset` (udpm URLs; others unchanged)."""
    if not url.startswith("udpm://") or offset == 0:
        return url
    m = re.match(r"udpm://([^:?]+)(?::(\d+))?(\?.*)?$", url)
    if not m:
        raise ValueError(f"cannot read the multicast group and port of {url}")
    return f"udpm://{m.group(1)}:{int(m.group(2) or 7667) + offset}{m.group(3) or ''}"


def channel_url(url: str, channel: str, prefix: str = "", traffic: str = "by-need") -> str:
    """The URL a channel travels on: with traffic by need, the URL's port +
    the channel's class offset (channels.h); else the URL itself."""
    if traffic != "by-need":
        return url
    base = channel[len(prefix) :] if prefix and channel.startswith(prefix) else channel
    offset = next((o for b, o in channel_ports().items() if base == b or base.startswith(b + "_")), 0)
    return class_url(url, offset)
