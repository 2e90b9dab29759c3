"""Where things are: repository, build tree, binaries, generated types."""
import os
import re
import sys
import sysconfig

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("CDI_BUILD_DIR", os.path.join(REPO, "build"))
LCMTYPES_PY = os.path.join(BUILD, "lcmtypes", "python")
if LCMTYPES_PY not in sys.path:
    sys.path.insert(0, LCMTYPES_PY)


def app(name):
    """Path of a built cdi executable (build/apps/NAME)."""
    path = os.path.join(BUILD, "apps", name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{path} is not built; run scripts/build.sh")
    return path


def lcm_tool(name):
    """The real LCM binary shipped in the wheel (not its Python wrapper,
    which does not forward signals to the child)."""
    path = os.path.join(sysconfig.get_paths()["purelib"], "bin", name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{path} missing: the lcm wheel is not installed in this venv")
    return path


def channel_names():
    """The channel names, read from messages/include/cdi/messages/channels.h,
    the single place they are defined."""
    header = os.path.join(REPO, "messages", "include", "cdi", "messages", "channels.h")
    with open(header) as f:
        names = re.findall(r'inline constexpr char k\w+\[\] = "(\w+)";', f.read())
    if not names:
        raise RuntimeError(f"could not read channel names from {header}")
    return names


def default_lcm_url(port=None):
    """cdi's default LCM URL (channels.h, kDefaultUrl), optionally on another
    port (the tests give each run its own)."""
    header = os.path.join(REPO, "messages", "include", "cdi", "messages", "channels.h")
    with open(header) as f:
        m = re.search(r'inline constexpr char kDefaultUrl\[\] = "([^"]+)";', f.read())
    if not m:
        raise RuntimeError(f"could not read kDefaultUrl from {header}")
    url = m.group(1)
    if port is not None:
        url = re.sub(r":\d+\?", f":{int(port)}?", url, count=1)
    return url


def config(relative):
    return os.path.join(REPO, relative)
