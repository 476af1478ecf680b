#!/usr/bin/env bash
# demo.sh BIN_DIR [options]: the simulated fleet on loopback (called by ./phm demo).
#
# One surface, two actuators (one with a growing turn-to-turn short), the sequencer flying missions,
# the feature, anomaly and prognostics services, and phm-watch showing the live state, until the
# monitored fault reaches end of life. Everything on the loopback interface, multicast off.
set -euo pipefail
BIN="$1"; shift
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

RATE="max"; SCENARIO="$ROOT/deploy/scenarios/demo.scn"; DOMAIN=0; HOURS=0; STATE=""; SECURE=0; WATCH=1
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
    -h|--help) usage; exit 0 ;;
    *) echo "unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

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
if [ "$SECURE" -eq 1 ]; then
  "$ROOT/deploy/security/phm-security" init --out "$RUN/security" \
    --participants ema_l1 ema_l2 sequencer feature anomaly prognostics watch >"$RUN/logs/security.log" 2>&1 \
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
start ema_l1 "$BIN/phm-ema-sim" --actuator ema_l1 --surface aileron_l --scenario "$SCENARIO" --state-dir "$STATE"
start ema_l2 "$BIN/phm-ema-sim" --actuator ema_l2 --surface aileron_l --scenario "$SCENARIO" --state-dir "$STATE"
SEED="$(sed -n 's/^seed *= *\([0-9]*\).*/\1/p' "$SCENARIO" | head -1)"
"$BIN/phm-sequencer" --surface aileron_l --actuators ema_l1 ema_l2 --seed "${SEED:-1}" --rate "$RATE" \
  --hours "$HOURS" --state-dir "$STATE" --domain "$DOMAIN" --dds-config "$(dds_config sequencer)" \
  >"$RUN/logs/sequencer.log" 2>&1 &
SEQ=$!
PIDS+=("$SEQ")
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
exit "$SEQ_RC"
