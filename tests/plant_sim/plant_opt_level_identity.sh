#!/bin/sh
# plant_opt_level_identity.sh RELEASE O0: plant_path_dump built against this build's plant library and
# from the plant's sources at -O0 must print the same bits (plant_path_dump.cpp).
set -eu
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$1" > "$dir/release.txt"
"$2" > "$dir/o0.txt"
lines=$(wc -l < "$dir/release.txt")
if [ "$lines" -lt 3 ]; then
  echo "the dump is incomplete:"; cat "$dir/release.txt"; exit 1
fi
if ! diff "$dir/o0.txt" "$dir/release.txt"; then
  echo "the -O0 and optimised plants differ (above: < -O0, > this build)"
  exit 1
fi
echo "$lines pair tests: -O0 and optimised plant identical"
cat "$dir/release.txt"
