#!/usr/bin/env bash
# Installs roslibjs (the npm package `roslib`, the standard rosbridge client) into a folder, for
# tests/cli/test_roslibjs.cpp, which drives a `robocoop serve-sim` robot with it.
# Idempotent: does nothing, and does not touch the network, when the pinned major is present.
# Usage: scripts/roslibjs-setup.sh [DIR]   (default: build/roslibjs; the test looks in
#        <build dir>/roslibjs, or in $ROBOCOOP_ROSLIBJS_DIR)
#
# roslib 2.x is an ES module and needs Node.js >= 20. Node 20 has no global WebSocket (only
# behind --experimental-websocket); roslib then falls back to the `ws` package, one of its own
# dependencies, so `roslib` is all there is to install.
set -euo pipefail

major=2
dir=${1:-build/roslibjs}

for tool in node npm; do
  command -v "$tool" >/dev/null ||
    { echo "roslibjs-setup: '$tool' not found: install Node.js >= 20 and npm" >&2; exit 1; }
done
node_major=$(node -p 'process.versions.node.split(".")[0]')
if ((node_major < 20)); then
  echo "roslibjs-setup: roslib $major.x needs Node.js >= 20, found $(node --version)" >&2
  exit 1
fi

installed() {
  # The version of roslib in $dir, or nothing; `ws` must be there too (roslib's WebSocket on Node).
  [[ -f $dir/node_modules/roslib/package.json && -f $dir/node_modules/ws/package.json ]] || return 0
  node -p 'require(process.argv[1]).version' "$(cd "$dir" && pwd)/node_modules/roslib/package.json"
}

version=$(installed)
if [[ $version == "$major".* ]]; then
  echo "roslibjs-setup: roslib $version present in $dir"
  exit 0
fi

echo "roslibjs-setup: installing roslib@$major into $dir"
mkdir -p "$dir"
npm install --prefix "$dir" --no-audit --no-fund --loglevel=error "roslib@$major"
version=$(installed)
[[ $version == "$major".* ]] ||
  { echo "roslibjs-setup: roslib@$major did not install into $dir" >&2; exit 1; }
echo "roslibjs-setup: roslib $version installed in $dir"
