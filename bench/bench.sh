#!/usr/bin/env bash
# bench.sh BUILD_DIR [--full] [COMPONENT ...]: the benchmarks behind docs/performance.md (./phm bench).
# bench.sh --targets [--full] [COMPONENT ...]: the build targets they need (./phm builds them first).
#
# For every row of a component's table in docs/performance.md (rows keyed `component.name`) it prints
# the figure measured here beside the documented one, read from that page. Components: suite sanitizers
# sim plant prognostics pipeline dashboard eval (default: all). suite and sanitizers are builds and
# whole-suite runs: their rows are printed, not measured. Each run is modest; --full adds the long ones:
# the demo's whole life on both plant paths (about 2.5 and 3 min), the fleet on the fast plant (about
# 6 min) and the pipeline's chain at 100/s with the built-in prognoser defaults. Raw outputs go to
# BUILD_DIR/bench-results/, never into the repo. Not part of ./phm test.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DOC="$ROOT/docs/performance.md"
COMPONENTS=(suite sanitizers sim plant prognostics pipeline dashboard eval)

TARGETS_ONLY=0
if [ "${1:-}" = "--targets" ]; then TARGETS_ONLY=1; shift; else BUILD="${1:?usage: bench.sh BUILD_DIR [--full] [COMPONENT ...]}"; shift; fi
FULL=0
CHOSEN=()
for a in "$@"; do
  case "$a" in
    --full) FULL=1 ;;
    *) [[ " ${COMPONENTS[*]} " == *" $a "* ]] || { echo "bench: unknown component '$a' (${COMPONENTS[*]})" >&2; exit 2; }
       CHOSEN+=("$a") ;;
  esac
done
[ ${#CHOSEN[@]} -gt 0 ] || CHOSEN=("${COMPONENTS[@]}")

targets_of() {
  case "$1" in
    sim) echo "phm-ema-sim phm-sequencer"; [ "$FULL" -eq 0 ] || echo "phm-feature phm-anomaly phm-prognostics phm-watch" ;;
    plant) echo phm_plant_sim_bench ;;
    prognostics) echo bench_prognostics ;;
    pipeline) echo phm-pipeline-bench ;;  # and the three services it depends on
    dashboard) echo bench_dashboard_sse ;;
    eval) [ "$FULL" -eq 0 ] || echo phm-eval ;;
  esac
}
if [ "$TARGETS_ONLY" -eq 1 ]; then
  for c in "${CHOSEN[@]}"; do targets_of "$c"; done | tr '\n' ' ' | xargs
  exit 0
fi

BIN="$BUILD/bin"
RES="$BUILD/bench-results"
mkdir -p "$RES"
CONF="file://$ROOT/deploy/dds/cyclone-loopback.xml"
declare -A MEASURED=()

note() { printf '[bench] %s\n' "$*" >&2; }
# measured FILE: read "key<TAB>figure" lines (what the parsers below print) into MEASURED.
measured() { local k v; while IFS=$'\t' read -r k v; do [ -n "$k" ] && MEASURED[$k]="$v"; done < "$1"; }

# gbench FILE PYTHON: run PYTHON with b = {benchmark name: (CPU µs, wall µs, counters)} read from Google
# Benchmark's JSON FILE (the medians where the runs were repeated); it prints "key<TAB>figure" lines.
gbench() {
  python3 -c "
import json, sys
scale = {'ns': 1e-3, 'us': 1.0, 'ms': 1e3, 's': 1e6}
runs = json.load(open(sys.argv[1]))['benchmarks']
repeated = any(r.get('run_type') == 'aggregate' for r in runs)
b = {}
for r in runs:
    if repeated and r.get('aggregate_name') != 'median':
        continue
    f = scale[r.get('time_unit', 'ns')]
    b[r.get('run_name', r['name'])] = (r['cpu_time'] * f, r['real_time'] * f, r)
$2" "$1"
}

bench_plant() {
  local json="$RES/plant.json"
  note "plant: phm_plant_sim_bench, 12 cases (about 30 s)"
  rm -f "$json"
  "$BIN/phm_plant_sim_bench" --benchmark_out="$json" --benchmark_out_format=json \
    --benchmark_filter='^BM_PairTestAveraged(Monolithic|CoSim)(ExpRk)?(/|$)|^BM_FloorAcquisitionPerTest|^BM_FloorPair(Rhs|ControllerUpdate|PwmPeriodStart)(/|$)|^BM_PairTestSwitchingMonolithic(/|$)|^BM_PairTestAveragedInterTurn/wf:0.0001/' \
    >"$RES/plant.log" 2>&1 || { note "phm_plant_sim_bench failed: $RES/plant.log"; return 0; }
  gbench "$json" "$(cat <<'PY'
c = {}  # by the name before its /min_time: or /iterations: suffix; the inter-turn cases by wf and mode
for name, v in b.items():
    parts = name.split("/")
    c["/".join(parts[:3]) if parts[0] == "BM_PairTestAveragedInterTurn" else parts[0]] = v
def ms(k): return c[k][0] / 1e3
def rt(k): return c[k][2].get("realtime_x", 0.0)
fm, rm = "BM_PairTestAveragedMonolithicExpRk", "BM_PairTestAveragedMonolithic"
fc, rc = "BM_PairTestAveragedCoSimExpRk", "BM_PairTestAveragedCoSim"
zig, bm, sw = "BM_FloorAcquisitionPerTestZiggurat", "BM_FloorAcquisitionPerTest", "BM_PairTestSwitchingMonolithic"
q, full = "BM_PairTestAveragedInterTurn/wf:0.0001/quasi_steady", "BM_PairTestAveragedInterTurn/wf:0.0001/full"
out = {}
if fm in c: out["plant.fast_mono"] = f"{ms(fm):.1f} ms ({rt(fm):.0f}×)"
if rm in c: out["plant.ref_mono"] = f"{ms(rm):.1f} ms ({rt(rm):.0f}×)" + (f"; fast {ms(rm) / ms(fm):.1f}× faster" if fm in c else "")
if fc in c: out["plant.fast_cosim"] = f"{ms(fc):.1f} ms ({rt(fc):.0f}×)" + (f"; {ms(rc) / ms(fc):.1f}× the reference" if rc in c else "")
if rc in c: out["plant.ref_cosim"] = f"{ms(rc):.1f} ms ({rt(rc):.0f}×)"
if zig in c: out["plant.acq_fast"] = f"{ms(zig):.2f} ms"
if bm in c: out["plant.acq_ref"] = f"{ms(bm):.2f} ms"
if sw in c: out["plant.switching"] = f"{ms(sw):.0f} ms ({rt(sw):.2f}×)"
for key, name in (("plant.rhs", "BM_FloorPairRhs"), ("plant.controller", "BM_FloorPairControllerUpdate"),
                  ("plant.valley", "BM_FloorPairPwmPeriodStart")):
    if name in c: out[key] = f"{c[name][0]:.2f} µs"
if q in c and full in c:
    out["plant.interturn"] = f"{ms(q):.0f} ms / {ms(full):.0f} ms" + (f" (healthy {ms(rm):.0f} ms)" if rm in c else "")
for k, v in out.items(): print(f"{k}\t{v}")
PY
)" >"$RES/plant.rows"
  measured "$RES/plant.rows"
}

bench_prognostics() {
  local json="$RES/prognostics.json"
  note "prognostics: bench_prognostics, 12 cases × 3 repetitions (about 1 min)"
  rm -f "$json"
  "$BIN/bench_prognostics" --benchmark_out="$json" --benchmark_out_format=json \
    --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_filter='^BM_(Exposure)?(FilterUpdate|PredictToEol|Start|Futures)(/|$)|^BM_(Serialize|Deserialize)State(/|$)|^BM_(FirstEstimate|Initialize)FromHistory/200/2/1/' \
    >"$RES/prognostics.log" 2>&1 || { note "bench_prognostics failed: $RES/prognostics.log"; return 0; }
  gbench "$json" "$(cat <<'PY'
def cpu(k): return b[k][0]
eu, ep, fu, fp = "BM_ExposureFilterUpdate", "BM_ExposurePredictToEol/", "BM_FilterUpdate", "BM_PredictToEol/"
out = {}
if eu in b: out["prog.exp_update"] = f"{cpu(eu):.1f} µs ({380 / cpu(eu):.1f}× GSAP)"
if ep + "300" in b and ep + "500" in b: out["prog.exp_predict"] = f"{cpu(ep + '300'):.1f} / {cpu(ep + '500'):.1f} µs"
if "BM_ExposureStart" in b: out["prog.exp_start"] = f"{cpu('BM_ExposureStart') / 1e3:.1f} ms"
if "BM_ExposureFutures" in b: out["prog.exp_futures"] = f"{cpu('BM_ExposureFutures') / 1e3:.0f} ms"
if fu in b: out["prog.update"] = f"{cpu(fu):.1f} µs"
if fp + "300" in b and fp + "450" in b: out["prog.predict"] = f"{cpu(fp + '300'):.0f} / {cpu(fp + '450'):.0f} µs"
if "BM_SerializeState" in b and "BM_DeserializeState" in b:
    out["prog.state"] = f"{cpu('BM_SerializeState'):.0f} / {cpu('BM_DeserializeState'):.0f} µs"
for key, name in (("prog.first", "BM_FirstEstimateFromHistory/200/2/1/real_time"),
                  ("prog.init", "BM_InitializeFromHistory/200/2/1/real_time")):
    if name in b: out[key] = f"{b[name][1]:.0f} µs wall, median of 3 (caller's CPU {b[name][0]:.0f})"
for k, v in out.items(): print(f"{k}\t{v}")
PY
)" >"$RES/prognostics.rows"
  measured "$RES/prognostics.rows"
}

bench_sim() {
  note "sim: bench/ema_sim/lockstep_bench.sh, 6 flight hours (16 coupled tests) and 8 in-process tests (about 30 s)"
  "$ROOT/bench/ema_sim/lockstep_bench.sh" "$BIN" 6 97 >"$RES/sim.log" 2>&1 || { note "lockstep_bench.sh failed: $RES/sim.log"; return 0; }
  python3 - "$RES/sim.log" >"$RES/sim.rows" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r"tests: (\d+), sequencer wall time ([\d.]+) s .*?, (\d+) ms per test", t)
if m: print(f"sim.test\t{m.group(3)} ms (sequencer wall / {m.group(1)} tests)")
ls = re.findall(r"(ema_l\d): per test \(median over \d+\) lockstep (\d+) ms = plant (\d+) ms \+ write (\d+) ms \+ wait (\d+) ms", t)
if ls:
    print("sim.lockstep\t" + "; ".join(f"{a} {l} ms: {p} / {w} / {x} ms" for a, l, p, w, x in ls))
    print("sim.overhead\t" + "; ".join(f"{a} {int(l) - int(p)} ms, {(int(l) - int(p)) / 2:.0f} µs per exchange" for a, l, p, _, _ in ls))
m = re.search(r"in-process co-simulated pair test .*?: median (\d+) ms over (\d+)", t)
if m: print(f"sim.cosim\t{m.group(1)} ms (median of {m.group(2)})")
PY
  measured "$RES/sim.rows"
  if [ "$FULL" -eq 1 ]; then
    local p key
    for p in fast reference; do
      key=sim.demo_fast; [ "$p" = fast ] || key=sim.demo_ref
      note "sim: the demo's whole life, --plant $p (about 3 min)"
      local t0 t1
      t0=$(date +%s)
      "$ROOT/tools/demo.sh" "$BIN" --no-watch --no-dashboard --no-hold --domain 63 --plant "$p" >"$RES/demo-$p.log" 2>&1 || true
      t1=$(date +%s)
      MEASURED[$key]="$(python3 - "$RES/demo-$p.log" "$((t1 - t0))" <<'PY'
import re, sys
t, wall = open(sys.argv[1]).read(), int(sys.argv[2])
s = re.search(r"phm demo summary \((\d+) s wall time", t)
r = re.search(r"run complete at ([\d.]+) flight hours: .*?\((\d+) tests, (\d+) aborted\)", t)
if not (s and r):
    print(f"failed: {sys.argv[1]}")
else:
    n = int(r.group(2))
    print(f"{wall // 60} min {wall % 60} s (sequencer run {s.group(1)} s, {int(s.group(1)) * 1000 // max(n, 1)} ms per test; {n} tests, {r.group(3)} aborted, {r.group(1)} h)")
PY
)"
    done
  fi
}

ddsperf_ceiling() {  # the transport alone, as bench/pipeline/run.sh measures it: mean kS/s of 180,000 B samples
  CYCLONEDDS_URI="$CONF" timeout 20 ddsperf -D 8 -i 79 sub >"$RES/ddsperf-sub.txt" 2>&1 &
  local sub=$!
  sleep 1
  CYCLONEDDS_URI="$CONF" timeout 20 ddsperf -D 7 -i 79 pub size 180000 >"$RES/ddsperf-pub.txt" 2>&1 || true
  wait "$sub" || true
  grep -o 'rate [0-9.]* kS/s' "$RES/ddsperf-sub.txt" | tail -5 | awk '{s += $2; n++; if (n == 1 || $2 < lo) lo = $2; if ($2 > hi) hi = $2}
    END {if (n) printf "%.2f %.1f %.1f\n", s / n, lo, hi}'
}

bench_pipeline() {
  local rec="$BUILD/bench/pipeline" B
  mkdir -p "$rec"
  B=("$BIN/phm-pipeline-bench" --bin "$BIN" --dds-config "$CONF" --domain 79 --log-level warn)
  note "pipeline: ddsperf, phm-feature alone (20 and 200 actuators, 3 writers), the chain (20 and 200 actuators), the chain at 100/s (about 2.5 min, and about 1 min more the first time, to record the lives)"
  local ceiling
  rm -f "$RES"/feature-*.json "$RES"/chain-*.json
  ceiling="$(ddsperf_ceiling)" || ceiling=""
  "${B[@]}" --stage feature --actuators 20 --writers 3 --record "$rec/life-600.bin" --life 600 --json "$RES/feature-20.json" >"$RES/pipeline.log" 2>&1 || true
  "${B[@]}" --stage feature --actuators 200 --writers 3 --record "$rec/life-200.bin" --life 200 --json "$RES/feature-200.json" >>"$RES/pipeline.log" 2>&1 || true
  "${B[@]}" --stage chain --actuators 20 --record "$rec/life-200.bin" --life 200 --json "$RES/chain-20.json" >>"$RES/pipeline.log" 2>&1 || true
  "${B[@]}" --stage chain --actuators 200 --record "$rec/life-200.bin" --life 200 --json "$RES/chain-200.json" >>"$RES/pipeline.log" 2>&1 || true
  "${B[@]}" --stage chain --actuators 20 --rate 100 --record "$rec/life-200.bin" --life 200 \
    --prognostics-config "$ROOT/deploy/config/prognostics.json" --json "$RES/chain-100-deployed.json" >>"$RES/pipeline.log" 2>&1 || true
  if [ "$FULL" -eq 1 ]; then
    "${B[@]}" --stage chain --actuators 20 --rate 100 --record "$rec/life-200.bin" --life 200 \
      --json "$RES/chain-100-builtin.json" >>"$RES/pipeline.log" 2>&1 || true
  fi
  python3 - "$RES" "$ceiling" >"$RES/pipeline.rows" <<'PY'
import json, os, sys
res, ceiling = sys.argv[1], sys.argv[2].split()
def load(n):
    p = os.path.join(res, n + ".json")
    return json.load(open(p)) if os.path.exists(p) else None
def row(key, figure):  # a run that did not complete (a missing figure) is reported, not fatal
    try:
        print(f"{key}\t{figure()}")
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        print(f"{key}\tincomplete run: see pipeline.log")
mean = float(ceiling[0]) * 1e3 if ceiling else None
if ceiling: row("pipe.ceiling", lambda: f"{ceiling[0]} kS/s ({ceiling[1]}–{ceiling[2]})")
for n, key in (("feature-20", "pipe.feature20"), ("feature-200", "pipe.feature200")):
    j = load(n)
    if j:
        row(key, lambda: (f"{100 * j['end_to_end_windows_per_s'] / mean:.0f} % of the ceiling, " if mean else "")
            + f"{j['end_to_end_windows_per_s']:.0f} windows/s ({j['windows']} windows)")
j = load("feature-200")
if j: row("pipe.feature_cpu", lambda: f"{j['services']['phm-feature']['cpu_ms_per_window']:.3f} ms (the bench {j['bench']['cpu_ms_per_window']:.3f} ms)")
def cpu(j, s): return j["services"][s]["cpu_ms_per_window"]
def mib(j, s): return j["services"][s]["vm_hwm_kb"] / 1024
def complete(j): return all(j[k]["count"] >= j["windows"] for k in ("feature", "anomaly"))
j = load("chain-20")
if j:
    row("pipe.chain20", lambda: f"{j['end_to_end_windows_per_s']:.0f} windows/s" + ("" if complete(j) else ", outputs missing"))
    row("pipe.chain_cpu", lambda: f"{cpu(j, 'phm-feature'):.2f}, {cpu(j, 'phm-anomaly'):.2f}, {cpu(j, 'phm-prognostics'):.2f} ms"
        f" (bench {j['bench']['cpu_ms_per_window']:.2f} ms)")
k = load("chain-200")
if k:
    row("pipe.chain200", lambda: f"{k['end_to_end_windows_per_s']:.0f} windows/s" + ("" if complete(k) else ", outputs missing"))
    row("pipe.hwm200", lambda: f"{mib(k, 'phm-feature'):.0f}, {mib(k, 'phm-anomaly'):.0f}, {mib(k, 'phm-prognostics'):.0f} MiB")
for n, key in (("chain-100-deployed", "pipe.p99_deployed"), ("chain-100-builtin", "pipe.p99_builtin")):
    r = load(n)
    if r: row(key, lambda: f"{r['rul']['published_latency_p99_ms']:.2f} ms (1 run)")
PY
  measured "$RES/pipeline.rows"
}

bench_dashboard() {
  note "dashboard: bench_dashboard_sse, 300 samples at 50/s and 3000 at 300/s (about 45 s)"
  local n r
  for n in 300 3000; do
    r=50; [ "$n" = 300 ] || r=300
    "$BIN/bench_dashboard_sse" --samples "$n" --rate "$r" >"$RES/dashboard-$n.log" 2>&1 || note "bench_dashboard_sse --samples $n: see $RES/dashboard-$n.log"
  done
  python3 - "$RES" >"$RES/dashboard.rows" <<'PY'
import os, re, sys
for n, tag in (("300", "50"), ("3000", "300")):
    p = os.path.join(sys.argv[1], f"dashboard-{n}.log")
    if not os.path.exists(p):
        continue
    for line in open(p):
        m = re.match(r"(1 measuring stream alone|\+\d+ streams.*churn)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+(\d+)", line)
        if m:
            key = ("dash.alone" if m.group(1).startswith("1 ") else "dash.load") + tag
            print(f"{key}\t{m.group(3)} / {m.group(4)} / {m.group(6)} ms, {int(m.group(7)) / 1024:.1f} MiB ({m.group(2)} of {n} received)")
PY
  measured "$RES/dashboard.rows"
}

bench_eval() {
  [ "$FULL" -eq 1 ] || return 0
  note "eval: the fleet's 20 lives on --plant fast-reference-noise, 2 jobs (about 6 min)"
  local t0 t1
  rm -rf "$RES/eval-fleet"
  t0=$(date +%s)
  if "$BIN/phm-eval" --scenarios "$ROOT/deploy/scenarios/index.tsv" --kind single --datasets 20 --jobs 2 --detector data \
       --plant fast-reference-noise --out "$RES/eval-fleet" >"$RES/eval.log" 2>&1; then
    t1=$(date +%s)
    MEASURED[eval.fleet_frn]="$((t1 - t0)) s"
  else
    MEASURED[eval.fleet_frn]="failed: $RES/eval.log"
  fi
}

# report COMPONENT: every row of its table in docs/performance.md, the figure measured here beside the
# documented one (the table's "now" column, markdown stripped).
report() {
  local prefix
  case "$1" in
    suite) prefix=suite ;; sanitizers) prefix=san ;; sim) prefix=sim ;; plant) prefix=plant ;;
    prognostics) prefix=prog ;; pipeline) prefix=pipe ;; dashboard) prefix=dash ;; eval) prefix=eval ;;
  esac
  printf '\n%-20s %-48s %s\n' "$1" "measured here" "documented (docs/performance.md)"
  local key doc here
  while IFS=$'\t' read -r key doc; do
    here="${MEASURED[$key]:-not run}"
    # padded by characters (printf's width counts bytes, and µ or × take two)
    printf '%-20s %s%*s %s\n' "$key" "$here" $((48 - ${#here} > 0 ? 48 - ${#here} : 0)) '' "$doc"
  done < <(awk -F'|' -v p="$prefix" '$2 ~ "^ *`" p "\\." {
      k = $2; n = $4; gsub(/[` ]/, "", k); gsub(/\*\*|`/, "", n); gsub(/^ +| +$/, "", n); print k "\t" n }' "$DOC")
}

note "commit $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- 2>/dev/null || echo ' (with local changes)'), $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores"
for c in "${CHOSEN[@]}"; do
  load0="$(cut -d' ' -f1-3 /proc/loadavg)"
  case "$c" in
    suite|sanitizers) ;;  # builds and whole-suite runs: the table's commands, not run here
    sim) bench_sim ;; plant) bench_plant ;; prognostics) bench_prognostics ;;
    pipeline) bench_pipeline ;; dashboard) bench_dashboard ;; eval) bench_eval ;;
  esac
  report "$c"
  case "$c" in
    suite|sanitizers) echo "(not measured by ./phm bench: each row's command is in docs/performance.md)" ;;
    eval) [ "$FULL" -eq 1 ] || echo "(the fleet runs take minutes: ./phm bench --full eval runs the fast plant's; the accuracy rows: phm-eval, docs/performance.md)" ;;
    *) echo "(load average $load0 before, $(cut -d' ' -f1-3 /proc/loadavg) after; raw output in $RES/)" ;;
  esac
done
