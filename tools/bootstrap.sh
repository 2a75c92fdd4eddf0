#!/usr/bin/env bash
# Installs what Coplan needs to build and test on a Debian machine (as root), then configures a build tree.
# Usage: tools/bootstrap.sh [BUILD_DIR] [extra cmake args...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
packages=(build-essential cmake ninja-build pkg-config tao-pegtl-dev nlohmann-json3-dev libeigen3-dev
          libgtest-dev libbenchmark-dev libtinyxml2-dev libgraphviz-dev python3)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Tools for the editor tests, by command: a machine may have node and npm from elsewhere.
command -v npm >/dev/null || missing+=(nodejs npm)
command -v nvim >/dev/null || missing+=(neovim)
# The report's browser test (tests/report): headless Chromium. Not for the demo
# (COPLAN_BOOTSTRAP=demo), which only writes the report.
if [ "${COPLAN_BOOTSTRAP:-}" != demo ]; then
  command -v chromium >/dev/null || missing+=(chromium)
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "bootstrap: missing packages: ${missing[*]}; run as root or install them with apt-get" >&2
    exit 2
  fi
  echo "bootstrap: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
build=${1:-"$here/build"}
shift || true
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$here" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
fi
