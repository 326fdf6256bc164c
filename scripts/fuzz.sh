#!/usr/bin/env bash
# Fuzzes the rosbridge message decoder (tests/fuzz) with clang's libFuzzer, ASan and UBSan for
# a while: what a network peer sends must never crash, hang or throw (docs/connector.md).
# Usage: scripts/fuzz.sh [SECONDS]   (default 30; needs clang, which .ci/run installs)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
out=build-fuzz
mkdir -p "$out/corpus"
clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I environment/include -I behaviours/include -I /usr/include/eigen3 \
  tests/fuzz/fuzz_rosbridge_decode.cpp environment/src/connectors/rosbridge_protocol.cpp \
  -o "$out/fuzz_rosbridge"
# New inputs go to the first directory (the build's), never into the shipped seeds.
"$out/fuzz_rosbridge" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 \
  "$out/corpus" tests/fuzz/corpus
