#!/usr/bin/env bash
# demo.sh BIN_DIR [options]: the simulated fleet on loopback (called by ./phm demo).
#
# One surface, two actuators (one with a growing turn-to-turn short), the sequencer flying missions,
# the feature, anomaly and prognostics services, phm-watch showing the live state and phm-dashboard
# serving the fleet page on http://127.0.0.1:PORT/, until the monitored fault reaches end of life.
# Everything on the loopback interface, multicast off; HTTP on 127.0.0.1 only.
set -euo pipefail
BIN="$1"; shift
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

RATE="max"; SCENARIO="$ROOT/deploy/scenarios/demo.scn"; DOMAIN=0; HOURS=0; STATE=""; SECURE=0; WATCH=1
DASHBOARD=1; DASH_PORT=8080; HOLD=auto; SURFACES=1; PLANT=reference
usage() {
  cat <<USAGE
./phm demo [options]
  --rate N|max      flight hours per second (default: max, as fast as the tests allow)
  --hours H         stop after H flight hours (default: at the monitored fault's end of life)
  --scenario FILE   degradation scenario (default: deploy/scenarios/demo.scn)
  --domain ID       DDS domain id (default: 0)
  --state-dir DIR   keep the services' state here (default: a fresh temporary directory)
  --secure          run with DDS Security (identities, governance, permissions made for this run)
  --no-watch        no live view; print the summary only
  --surfaces N      fly N surfaces (1 to 8, default 1): the first is --scenario's, each further one
                    has its own seed and scenario, every other one healthy (the demo still ends with
                    the first surface's end of life)
  --dashboard-port N  the fleet dashboard's port on 127.0.0.1 (default: 8080, or any free one if taken)
  --no-dashboard    no fleet dashboard
  --plant P         the simulators' plant path: reference (default), fast or fast-reference-noise
                    (docs/plant-model.md "Fast path")
  --hold | --no-hold  after the end of life keep the dashboard's page up until Ctrl-C (default: hold
                    when the output is a terminal)
  -h, --help        this text
USAGE
}
while [ $# -gt 0 ]; do
  case "$1" in
    --rate) RATE="$2"; shift 2 ;;
    --hours) HOURS="$2"; shift 2 ;;
    --scenario) SCENARIO="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --state-dir) STATE="$2"; shift 2 ;;
    --secure) SECURE=1; shift ;;
    --no-watch) WATCH=0; shift ;;
    --surfaces) SURFACES="$2"; shift 2 ;;
    --dashboard-port) DASH_PORT="$2"; shift 2 ;;
    --no-dashboard) DASHBOARD=0; shift ;;
    --plant) PLANT="$2"; shift 2 ;;
    --hold) HOLD=1; shift ;;
    --no-hold) HOLD=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

[[ "$SURFACES" =~ ^[1-8]$ ]] || { echo "--surfaces: '$SURFACES' is not 1 to 8" >&2; exit 2; }

RUN="$(mktemp -d /tmp/phm-demo.XXXXXX)"
[ -n "$STATE" ] || STATE="$RUN/state"
mkdir -p "$STATE" "$RUN/logs"
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT INT TERM

# DDS configuration per participant: loopback, or loopback plus DDS Security.
dds_config() {  # $1: participant name
  if [ "$SECURE" -eq 1 ]; then echo "file://$RUN/security/$1/cyclone.xml"; else echo "file://$ROOT/deploy/dds/cyclone-loopback.xml"; fi
}
# Surfaces 2..N: a surface id, two actuator ids and a generated scenario each (odd ones degrade at
# their own speed, even ones are healthy).
EXTRA_SURFACES=(aileron_r elevator_l elevator_r rudder spoiler_l spoiler_r flap_l)
extra_participants() {
  local k
  for ((k = 2; k <= SURFACES; k++)); do printf 'ema_s%da ema_s%db sequencer_s%d ' "$k" "$k" "$k"; done
}
if [ "$SECURE" -eq 1 ]; then
  "$ROOT/deploy/security/phm-security" init --out "$RUN/security" \
    --participants ema_l1 ema_l2 sequencer feature anomaly prognostics watch fleetdash $(extra_participants) \
    >"$RUN/logs/security.log" 2>&1 \
    || { echo "creating the DDS Security credentials failed: see $RUN/logs/security.log" >&2; exit 1; }
fi

start() {  # $1: participant (for its DDS config and log), rest: command line
  local name="$1"; shift
  "$@" --domain "$DOMAIN" --dds-config "$(dds_config "$name")" >"$RUN/logs/$name.log" 2>&1 &
  PIDS+=("$!")
}

echo "phm demo: logs and state in $RUN"
start feature "$BIN/phm-feature" --state-dir "$STATE"
start anomaly "$BIN/phm-anomaly" --state-dir "$STATE" --config "$ROOT/deploy/config/anomaly.json"
start prognostics "$BIN/phm-prognostics" --state-dir "$STATE" --config "$ROOT/deploy/config/prognostics.json"
start ema_l1 "$BIN/phm-ema-sim" --actuator ema_l1 --surface aileron_l --scenario "$SCENARIO" --state-dir "$STATE" --plant "$PLANT"
start ema_l2 "$BIN/phm-ema-sim" --actuator ema_l2 --surface aileron_l --scenario "$SCENARIO" --state-dir "$STATE" --plant "$PLANT"
if [ "$DASHBOARD" -eq 1 ]; then
  # 8080 taken (another demo, another server): any free port, printed below.
  if (exec 3<>"/dev/tcp/127.0.0.1/$DASH_PORT") 2>/dev/null; then
    echo "phm demo: port $DASH_PORT on 127.0.0.1 is in use; the dashboard takes a free one"
    DASH_PORT=0
  fi
  start fleetdash "$BIN/phm-dashboard" --http-address 127.0.0.1 --http-port "$DASH_PORT" --port-file "$RUN/dashboard.port"
  for _ in $(seq 100); do [ -s "$RUN/dashboard.port" ] && break; sleep 0.1; done
  if [ -s "$RUN/dashboard.port" ]; then
    DASH_URL="http://127.0.0.1:$(cat "$RUN/dashboard.port")/"
    echo "phm demo: fleet dashboard on $DASH_URL"
  else
    echo "phm demo: the dashboard did not start: see $RUN/logs/fleetdash.log" >&2
  fi
fi
SEED="$(sed -n 's/^seed *= *\([0-9]*\).*/\1/p' "$SCENARIO" | head -1)"
"$BIN/phm-sequencer" --surface aileron_l --actuators ema_l1 ema_l2 --seed "${SEED:-1}" --rate "$RATE" \
  --hours "$HOURS" --state-dir "$STATE" --domain "$DOMAIN" --dds-config "$(dds_config sequencer)" \
  >"$RUN/logs/sequencer.log" 2>&1 &
SEQ=$!
PIDS+=("$SEQ")
for ((k = 2; k <= SURFACES; k++)); do
  surf="${EXTRA_SURFACES[$((k - 2))]}"; a="ema_s${k}a"; b="ema_s${k}b"; scn="$RUN/surface_$k.scn"
  {
    echo "# generated by tools/demo.sh --surfaces: surface $k"
    echo "seed = $((2017 + 101 * k))"
    echo "surface = $surf"
    echo "[actuator $a]"
    if [ $((k % 2)) -eq 1 ]; then
      echo "fault_phase = a"; echo "degradation_speed = 0.$((5 + k))"; echo "initial_fault_ratio = 1e-4"
    else
      echo "fault_phase = none"
    fi
    echo "[actuator $b]"
    echo "fault_phase = none"
  } >"$scn"
  mkdir -p "$STATE/surface_$k"
  start "$a" "$BIN/phm-ema-sim" --actuator "$a" --surface "$surf" --scenario "$scn" --state-dir "$STATE/surface_$k" --plant "$PLANT"
  start "$b" "$BIN/phm-ema-sim" --actuator "$b" --surface "$surf" --scenario "$scn" --state-dir "$STATE/surface_$k" --plant "$PLANT"
  start "sequencer_s$k" "$BIN/phm-sequencer" --surface "$surf" --actuators "$a" "$b" --seed "$((2017 + 101 * k))" \
    --rate "$RATE" --hours "$HOURS" --state-dir "$STATE/surface_$k" --instance "$surf"
done
[ "$SURFACES" -gt 1 ] && echo "phm demo: $SURFACES surfaces (logs: $RUN/logs/)"
if [ "$WATCH" -eq 1 ] && [ -t 1 ]; then
  "$BIN/phm-watch" --domain "$DOMAIN" --dds-config "$(dds_config watch)" --log-level warn &
  WATCH_PID=$!
  PIDS+=("$WATCH_PID")
fi
T0=$(date +%s)
set +e
wait "$SEQ"
SEQ_RC=$?
set -e
[ -n "${WATCH_PID:-}" ] && kill -TERM "$WATCH_PID" 2>/dev/null && wait "$WATCH_PID" 2>/dev/null
echo
echo "=== phm demo summary ($(( $(date +%s) - T0 )) s wall time, sequencer exit $SEQ_RC) ==="
grep -h "run complete" "$RUN/logs/sequencer.log" | sed 's/.*info: //' || true
"$BIN/phm-watch" --once --wait 2 --domain "$DOMAIN" --dds-config "$(dds_config watch)" --log-level warn
if [ "$HOLD" = auto ]; then if [ -t 1 ]; then HOLD=1; else HOLD=0; fi; fi
if [ -n "${DASH_URL:-}" ] && [ "$HOLD" -eq 1 ]; then
  echo "phm demo: the life has ended; the fleet dashboard stays on $DASH_URL until Ctrl-C"
  # The other services keep running too, so the services' table stays up. `wait` on a background
  # sleep, not a foreground one: bash runs the INT/TERM trap (cleanup) only once a foreground child ends.
  while :; do
    sleep 3600 &
    PIDS+=("$!")  # cleanup ends it too
    wait "$!" || break
  done
fi
exit "$SEQ_RC"
