#!/usr/bin/env bash
# lockstep_bench.sh BIN_DIR [HOURS] [DOMAIN]: where the time of a DDS-coupled test goes (issue 4).
#
# Runs a phm-ema-sim pair and phm-sequencer (--rate max) for HOURS flight hours (default 6, i.e.
# 16 tests) on loopback, without the PHM services, then the same number of in-process co-simulated
# pair tests (phm-ema-sim run-test --cosim, same plant, no DDS). Prints, per test: the sequencer's
# wall time, each simulator's lockstep split (plant, force write, wait for the partner; from its
# debug log) and the in-process time, so that the DDS lockstep overhead is coupled minus in-process.
# Results go to docs/performance.md ("DDS-coupled simulation"). State the load average with them.
set -euo pipefail
BIN="$1"; HOURS="${2:-6}"; DOMAIN="${3:-97}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
CFG="file://$ROOT/deploy/dds/cyclone-loopback.xml"
RUN="$(mktemp -d /tmp/phm-lockstep.XXXXXX)"
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$RUN"
}
trap cleanup EXIT INT TERM
cat >"$RUN/pair.scn" <<SCN
seed = 3
surface = aileron_l
[actuator ema_l1]
fault_phase = a
degradation_speed = 1.0
[actuator ema_l2]
fault_phase = none
SCN
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for a in ema_l1 ema_l2; do
  "$BIN/phm-ema-sim" --actuator "$a" --surface aileron_l --scenario "$RUN/pair.scn" --domain "$DOMAIN" \
    --dds-config "$CFG" --log-level debug >"$RUN/$a.log" 2>&1 &
  PIDS+=("$!")
done
T0=$(date +%s.%N)
"$BIN/phm-sequencer" --seed 3 --hours "$HOURS" --domain "$DOMAIN" --dds-config "$CFG" --log-level info \
  >"$RUN/sequencer.log" 2>&1
T1=$(date +%s.%N)
FIRST=$(grep -m1 -h "lockstep:" "$RUN/ema_l1.log" >/dev/null && echo yes || echo no)
[ "$FIRST" = yes ] || { echo "no test ran; logs:"; cat "$RUN"/*.log; exit 1; }
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$RUN" "$T0" "$T1" <<'PY'
import re, sys, statistics as st
run, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
pat = re.compile(r"test (\d+) lockstep: ([\d.]+) ms total, plant ([\d.]+) ms, write ([\d.]+) ms, wait for partner ([\d.]+) ms")
tests = {}
for a in ("ema_l1", "ema_l2"):
    for line in open(f"{run}/{a}.log"):
        m = pat.search(line)
        if m:
            tests.setdefault(a, []).append([float(x) for x in m.groups()[1:]])
n = len(tests.get("ema_l1", []))
print(f"tests: {n}, sequencer wall time {t1 - t0:.2f} s (process start and discovery included), {(t1 - t0) / max(n, 1) * 1000:.0f} ms per test")
for a, rows in tests.items():
    rows = rows[1:] if len(rows) > 2 else rows  # the first test includes the first-touch costs
    cols = list(zip(*rows))
    print(f"{a}: per test (median over {len(rows)}) lockstep {st.median(cols[0]):.0f} ms = plant {st.median(cols[1]):.0f} ms"
          f" + write {st.median(cols[2]):.0f} ms + wait {st.median(cols[3]):.0f} ms")
PY
CO=()
for s in $(seq 1 8); do
  CO+=("$("$BIN/phm-ema-sim" run-test --cosim --fault-ratio 0.001 --seed "$s" --json | python3 -c 'import sys,json; print(json.load(sys.stdin)["wall_time_s"])')")
done
python3 -c "import sys,statistics as st; v=[float(x) for x in sys.argv[1:]]; print(f'in-process co-simulated pair test (both actuators, one thread): median {st.median(v)*1000:.0f} ms over {len(v)}')" "${CO[@]}"
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
