"""Where things are: repository, build tree, binaries, generated types."""

import functools
import json
import os
import re
import sys
import sysconfig
from dataclasses import dataclass
from typing import Any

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


CHANNELS_FILE = os.path.join(REPO, "messages", "channels.json")


@dataclass(frozen=True)
class Channels:
    """What messages/channels.json defines."""

    ports: dict[str, int]  # {base channel name: port offset of its traffic class}, in the file's order
    url: str  # the default LCM URL


def load_channels(path: str) -> Channels:
    """A channels file such as messages/channels.json, the one source of cdi's
    channel names, traffic classes and default URL (CMake writes the C++ header
    cdi/messages/channels.h from it).

    @throws RuntimeError naming the file and the key for a file that is not
        JSON, a missing key, a value of the wrong type or an unknown class
    """
    with open(path, encoding="utf-8") as f:
        try:
            data = json.load(f)
        except json.JSONDecodeError as e:
            raise RuntimeError(f"{path}: not JSON: {e}") from e

    def get(obj: Any, key: str, kind: type, where: str) -> Any:
        value = obj.get(key) if isinstance(obj, dict) else None
        if not isinstance(value, kind) or isinstance(value, bool):
            raise RuntimeError(
                f"{path}: key {where}{key}: {value!r} (expected {'a list' if kind is list else kind.__name__})"
            )
        return value

    classes = {
        get(c, "constant", str, f"traffic_classes.{i}."): get(c, "offset", int, f"traffic_classes.{i}.")
        for i, c in enumerate(get(data, "traffic_classes", list, ""))
    }
    ports: dict[str, int] = {}
    for i, c in enumerate(get(data, "channels", list, "")):
        cls = get(c, "class", str, f"channels.{i}.")
        if cls not in classes:
            raise RuntimeError(
                f"{path}: key channels.{i}.class: {cls!r} (expected a constant of traffic_classes: "
                f"{', '.join(classes)})"
            )
        ports[get(c, "name", str, f"channels.{i}.")] = classes[cls]
    return Channels(ports, get(get(data, "default_url", dict, ""), "value", str, "default_url."))


@functools.cache
def _channels() -> Channels:
    """messages/channels.json, read once."""
    return load_channels(CHANNELS_FILE)


def channel_names() -> list[str]:
    """cdi's channel base names, in the order of messages/channels.json."""
    return list(_channels().ports)


def default_lcm_url(port: int | None = None) -> str:
    """cdi's default LCM URL (kDefaultUrl), optionally on another port (the
    tests give each run its own)."""
    url = _channels().url
    if port is not None:
        url = re.sub(r":\d+\?", f":{int(port)}?", url, count=1)
    return url


def config(relative: str) -> str:
    return os.path.join(REPO, relative)


def channel_ports() -> dict[str, int]:
    """{base channel name: port offset} (messages/channels.json, kChannelPorts in C++)."""
    return dict(_channels().ports)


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
    the channel's class offset (messages/channels.json); else the URL itself."""
    if traffic != "by-need":
        return url
    base = channel[len(prefix) :] if prefix and channel.startswith(prefix) else channel
    offset = next((o for b, o in channel_ports().items() if base == b or base.startswith(b + "_")), 0)
    return class_url(url, offset)
