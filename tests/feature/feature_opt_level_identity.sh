#!/bin/sh
# feature_opt_level_identity.sh BUILT UNOPTIMISED: the features of feature_isa_dump from this build's
# library and from the core's sources compiled at -O0 (as in a Debug build) must be identical to the last
# bit: a feature does not depend on the optimisation level (services/feature/core/src/lanes.hpp).
set -eu
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$1" > "$dir/built.txt"
"$2" > "$dir/unoptimised.txt"
lines=$(wc -l < "$dir/built.txt")
if [ "$lines" -lt 15 ] || grep -q rejected "$dir/built.txt"; then
  echo "the dump is incomplete or a window was rejected:"; cat "$dir/built.txt"; exit 1
fi
if ! diff "$dir/built.txt" "$dir/unoptimised.txt"; then
  echo "the -O0 build gives different features (above: < this build, > -O0)"
  exit 1
fi
echo "$((lines - 1)) windows: features of this build and of the -O0 build identical"
