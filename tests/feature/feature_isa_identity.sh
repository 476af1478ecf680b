#!/bin/sh
# feature_isa_identity.sh DISPATCHING BASELINE: the features of feature_isa_dump built both ways must be
# identical to the last bit (feature_isa_dump.cpp). Skipped (77) on a CPU without AVX2, where both builds
# run the same code.
set -eu
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$1" > "$dir/dispatching.txt"
"$2" > "$dir/baseline.txt"
if ! grep -q '^cpu avx2$' "$dir/dispatching.txt"; then
  echo "this CPU has no AVX2: both builds run the baseline code, nothing to compare"
  exit 77
fi
lines=$(wc -l < "$dir/dispatching.txt")
if [ "$lines" -lt 15 ] || grep -q rejected "$dir/dispatching.txt"; then
  echo "the dump is incomplete or a window was rejected:"; cat "$dir/dispatching.txt"; exit 1
fi
if ! diff "$dir/baseline.txt" "$dir/dispatching.txt"; then
  echo "the AVX2 and baseline builds give different features (above: < baseline, > AVX2)"
  exit 1
fi
echo "$((lines - 1)) windows: AVX2 and baseline features identical"
