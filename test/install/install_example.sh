#!/usr/bin/env bash
# ctest install.example: installs cdi into a temporary prefix, copies the
# out-of-tree example somewhere the source tree is not, configures, builds
# and runs it against the installed package only; also checks that every
# installed app answers --version with the project version.
#   install_example.sh BUILD_DIR SOURCE_DIR VERSION
set -euo pipefail
build=$1 src=$2 version=$3
work=$(mktemp -d /tmp/cdi-install-XXXXXX)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cp -r "$src/examples/embed_observer" "$work/example"
# As docs/guides/cmake-package.md says: only the prefix is given (the package
# finds Pinocchio where cdi's build found it, in the venv's wheel); no path
# into the source or build tree other than the venv the wheels live in.
cmake -S "$work/example" -B "$work/example-build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >/dev/null
if grep -r -e "$src" -e "$build" "$work/example-build/CMakeCache.txt" "$work/prefix/lib/cmake/cdi" | grep -vq "$src/.venv/"; then
  echo "install.example: the example's build or the installed package refers to the source or build tree" >&2
  grep -rn -e "$src" -e "$build" "$work/example-build/CMakeCache.txt" "$work/prefix/lib/cmake/cdi" | grep -v "$src/.venv/" | head >&2
  exit 1
fi
cmake --build "$work/example-build" >/dev/null
"$work/example-build/embed_observer"
# With the LCM wheel on the prefix path too (the guide's other case), the LCM
# targets appear beside the core ones.
site=$("$src/.venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
mkdir -p "$work/lcm-user"
cat >"$work/lcm-user/CMakeLists.txt" <<'CML'
cmake_minimum_required(VERSION 3.22)
project(lcm_user LANGUAGES CXX)
find_package(cdi 0.2 CONFIG REQUIRED)
foreach(t cdi::observer cdi::messages cdi::recording)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "${t} is not a target of the installed package")
  endif()
endforeach()
CML
cmake -S "$work/lcm-user" -B "$work/lcm-user-build" -DCMAKE_PREFIX_PATH="$work/prefix;$site" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >/dev/null
for app in cdi-plant cdi-observer cdi-reaction cdi-calibrate cdi-reference cdi-sweep cdi-import; do
  got=$("$work/prefix/bin/$app" --version)
  [[ "$got" == "$app $version" ]] || { echo "install.example: '$app --version' said '$got', expected '$app $version'" >&2; exit 1; }
done
test -f "$work/prefix/include/cdi/arm_state_t.hpp" || { echo "install.example: lcmtypes C++ headers not installed" >&2; exit 1; }
test -f "$work/prefix/share/cdi/python/cdi/arm_state_t.py" || { echo "install.example: lcmtypes Python not installed" >&2; exit 1; }
# cdi/messages/channels.h is generated at configure time (messages/channels.json): installed, and the same
# header the build compiled.
cmp -s "$work/prefix/include/cdi/messages/channels.h" "$build/generated/messages/include/cdi/messages/channels.h" ||
  { echo "install.example: cdi/messages/channels.h not installed as generated into $build/generated" >&2; exit 1; }
test -f "$work/prefix/share/java/cdi_lcmtypes.jar" || { echo "install.example: lcmtypes jar not installed" >&2; exit 1; }
# The Python tools carry the same version (python/pyproject.toml, console scripts in .venv).
grep -q "^version = \"$version\"" "$src/python/pyproject.toml" ||
  { echo "install.example: python/pyproject.toml's version is not $version" >&2; exit 1; }
for tool in cdi-run cdi-plot; do
  got=$("$src/.venv/bin/$tool" --version)
  [[ "$got" == "$tool $version" ]] || { echo "install.example: '$tool --version' said '$got', expected '$tool $version'" >&2; exit 1; }
done
echo "install.example: installed, built and ran the example against $work/prefix; --version of every app: $version"
