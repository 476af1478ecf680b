#!/bin/sh
# bench/pipeline/run.sh: the pipeline benchmark and the transport's ceiling in one run (docs/performance.md,
# "Pipeline"). Configured into the build dir: sh <build>/bench/pipeline/run.sh [actuators] [life]
# Writes its JSON figures and the ddsperf output next to itself (the build dir), never into the repo.
set -eu
BIN="@PROJECT_BINARY_DIR@/bin"
OUT="@CMAKE_CURRENT_BINARY_DIR@"
CONF="file://@PROJECT_SOURCE_DIR@/deploy/dds/cyclone-loopback.xml"
N="${1:-20}"
LIFE="${2:-200}"
TAG="${3:-$N}"
DOMAIN=79
REC="$OUT/life-$LIFE.bin"
SVC="${SERVICES_BIN:-$BIN}"
B="$BIN/phm-pipeline-bench --bin $SVC --dds-config $CONF --domain $DOMAIN --log-level warn"
echo "load before: $(cat /proc/loadavg); services from $SVC"
if [ -z "${NO_DDSPERF:-}" ]; then
# The transport alone: ddsperf on the same loopback config, samples of one window's size.
BYTES=$(( 9 * 5000 * 4 ))
export CYCLONEDDS_URI="$CONF"
timeout 20 ddsperf -D 8 -i $DOMAIN sub > "$OUT/ddsperf-sub.txt" 2>&1 &
SUB=$!
sleep 1
timeout 20 ddsperf -D 7 -i $DOMAIN pub size $BYTES > "$OUT/ddsperf-pub.txt" 2>&1 || true
wait $SUB || true
timeout 20 ddsperf -D 6 -i $DOMAIN pong > "$OUT/ddsperf-pong.txt" 2>&1 &
PONG=$!
sleep 1
timeout 20 ddsperf -D 5 -i $DOMAIN ping size $BYTES > "$OUT/ddsperf-ping.txt" 2>&1 || true
wait $PONG || true
unset CYCLONEDDS_URI
echo "ddsperf throughput (kS/s per second of the run):"
grep -o 'rate [0-9.]* kS/s' "$OUT/ddsperf-sub.txt" | tail -5 | tr '\n' ' '; echo
echo "ddsperf round trip (ping-pong, $BYTES B):"
grep ' mean ' "$OUT/ddsperf-ping.txt" | tail -2
fi
# The pipeline.
# phm-feature alone at N actuators and at 200, with each number of writer threads in WRITERS. Each run
# has at least 12,000 windows, long enough for a sustained rate (a run of 4,000 includes its start in a
# large part of its time): the life is LIFE windows, or longer for fewer actuators (at most 2000).
RUNS=""
for FN in $(echo "$N ${FEATURE_ACTUATORS:-200}" | tr ' ' '\n' | sort -un); do
  FL=$(( (12000 + FN - 1) / FN )); [ "$FL" -lt "$LIFE" ] && FL=$LIFE; [ "$FL" -gt 2000 ] && FL=2000
  for W in ${WRITERS:-1}; do
    $B --stage feature --actuators "$FN" --writers "$W" --record "$OUT/life-$FL.bin" --life "$FL" \
      --json "$OUT/feature-max-n$FN-w$W-$TAG.json" > /dev/null
    RUNS="$RUNS feature-max-n$FN-w$W"
  done
done
$B --record "$REC" --life "$LIFE" --stage chain --actuators "$N" --json "$OUT/chain-max-$TAG.json" > /dev/null
$B --record "$REC" --life "$LIFE" --stage chain --actuators "$N" --rate 100 --json "$OUT/chain-100-$TAG.json" > /dev/null
for f in $RUNS chain-max chain-100; do echo "== $f-$TAG"; cat "$OUT/$f-$TAG.json"; done
echo "load after: $(cat /proc/loadavg)"
