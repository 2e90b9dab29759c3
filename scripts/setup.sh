#!/usr/bin/env bash
# Installs everything cdi needs on Debian 12, idempotently:
#   - Debian packages (compiler, CMake, Simbody, SUNDIALS, Eigen, yaml-cpp,
#     tinyxml2 (URDF), CLI11, GoogleTest, Google Benchmark, iproute2, a headless
#     JDK for the Java message types and lcm-spy, Doxygen for the C++ API
#     reference; slurm-wlm and munge for the single-node Slurm cluster of
#     test_slurm and cdi_tools.bench_slurm; clang with its sanitizer and
#     libFuzzer runtimes and OpenMP for the fuzz build, scripts/fuzz.sh;
#     clang-format for the C++ style check of scripts/lint.sh, clang-tidy for
#     scripts/tidy.sh);
#   - a project-local Python venv in .venv with the official LCM wheel
#     (liblcm, lcm-gen, lcm-logger, lcm-logplayer, lcmConfig.cmake), numpy and
#     matplotlib, MkDocs (the documentation site), ruff and mypy (the Python
#     checks, scripts/lint.sh), Pinocchio's C++ library
#     (libpinocchio), the robot URDFs of example-robot-data (under
#     site-packages/cmeel.prefix/share/example-robot-data), and cdi's own
#     tools (python/pyproject.toml, editable:
#     .venv/bin/cdi-run, .venv/bin/cdi-plot).
# Run as root (apt). A second run does nothing but check. Exits non-zero and
# names what is missing when it cannot install it.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

apt_packages=(
  build-essential cmake ninja-build pkg-config git
  libsimbody-dev libsundials-dev libeigen3-dev
  libyaml-cpp-dev libtinyxml2-dev libcli11-dev libgtest-dev libbenchmark-dev libsodium-dev
  iproute2 util-linux default-jdk-headless doxygen
  python3 python3-venv
  slurm-wlm munge clang libclang-rt-14-dev libomp-14-dev clang-format clang-tidy-14
)

missing=()
for p in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: missing Debian packages: ${missing[*]}" >&2
    echo "setup: run as root, or: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  if ! apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/cdi-apt.log 2>&1; then
    echo "setup: apt-get install failed; see /tmp/cdi-apt.log" >&2
    tail -20 /tmp/cdi-apt.log >&2
    exit 1
  fi
fi

venv="$repo/.venv"
req="$repo/scripts/requirements.txt"
stamp="$venv/.cdi-requirements"
if [[ ! -x "$venv/bin/python" ]]; then
  echo "setup: creating Python venv in $venv"
  python3 -m venv "$venv" || { echo "setup: python3 -m venv failed (is python3-venv installed?)" >&2; exit 1; }
fi
if ! cmp -s "$req" "$stamp"; then
  echo "setup: installing Python packages from $req"
  if ! "$venv/bin/pip" install -q --disable-pip-version-check -r "$req"; then
    echo "setup: pip install failed; the LCM wheel (lcm==1.5.3), numpy, matplotlib and example-robot-data come from PyPI" >&2
    exit 1
  fi
  cp "$req" "$stamp"
fi
# cdi's own Python tools, editable (console scripts cdi-run, cdi-plot run this tree).
pyproject="$repo/python/pyproject.toml"
tools_stamp="$venv/.cdi-tools"
if ! cmp -s "$pyproject" "$tools_stamp" || [[ ! -x "$venv/bin/cdi-plot" ]]; then
  echo "setup: installing cdi's Python tools (python/pyproject.toml) into $venv"
  if ! "$venv/bin/pip" install -q --disable-pip-version-check --no-deps --no-build-isolation -e "$repo/python"; then
    echo "setup: pip install -e python/ failed (it needs setuptools >= 64 in the venv)" >&2
    exit 1
  fi
  cp "$pyproject" "$tools_stamp"
fi
# Every tool the build and the tests call must be here.
for tool in "$venv/bin/lcm-gen" "$venv/bin/lcm-logger" "$venv/bin/lcm-logplayer" "$venv/bin/cdi-run" "$venv/bin/cdi-plot" "$venv/bin/mkdocs" \
            "$venv/bin/ruff" "$venv/bin/mypy"; do
  [[ -x "$tool" ]] || { echo "setup: $tool is missing after install" >&2; exit 1; }
done
"$venv/bin/python" -c "import lcm, numpy, matplotlib" || { echo "setup: python modules lcm/numpy/matplotlib not importable" >&2; exit 1; }
site="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
panda_urdf="$site/cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf"
[[ -f "$panda_urdf" ]] || { echo "setup: $panda_urdf is missing (example-robot-data wheel)" >&2; exit 1; }
