#!/usr/bin/env bash
# units_security_test.sh STAGE MAX: `systemd-analyze security --offline=yes` rates every installed
# service unit (the template as the instance phm-ema-sim@ema_l1) at MAX or better (lower is
# better; 10 is an unhardened service). Prints the score of each. phm.target runs no process and
# is not rated. Self-check first: an unhardened copy of a unit must score worse than MAX.
set -uo pipefail
STAGE="$1"; MAX="$2"
UNITDIR="$STAGE/lib/systemd/system"
SCRATCH="$(mktemp -d)"; trap 'rm -rf "$SCRATCH"' EXIT
FAILED=0
fail() { echo "FAIL: $*" >&2; FAILED=1; }

score() {  # $1: unit file or name; prints the overall exposure, fails if there is none
  local out s
  out="$(cd "$SCRATCH" && systemd-analyze security --offline=yes --no-pager "$1" 2>&1)"
  s="$(printf '%s\n' "$out" | sed -n 's/.*Overall exposure level for [^:]*: \([0-9][0-9]*\.[0-9]\).*/\1/p')"
  [ -n "$s" ] || { printf '%s\n' "$out" >&2; return 1; }
  echo "$s"
}
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }

# Self-check: the hardening block removed.
sed '/^# --- hardening/,/^\[Install\]/{/^\[Install\]/!d}' "$UNITDIR/phm-feature.service" >"$SCRATCH/phm-feature.service"
bare="$(score "$SCRATCH/phm-feature.service")" || fail "self-check: no score"
if le "${bare:-0}" "$MAX"; then fail "self-check: an unhardened unit scored $bare <= $MAX"; fi
echo "self-check: without the hardening block phm-feature scores $bare"

ln -s "$UNITDIR/phm-ema-sim@.service" "$SCRATCH/phm-ema-sim@ema_l1.service"
for u in "$SCRATCH/phm-ema-sim@ema_l1.service" "$UNITDIR/phm-sequencer.service" "$UNITDIR/phm-feature.service" \
         "$UNITDIR/phm-anomaly.service" "$UNITDIR/phm-prognostics.service" "$UNITDIR/phm-dashboard.service"; do
  s="$(score "$u")" || { fail "$(basename "$u"): no score"; continue; }
  if le "$s" "$MAX"; then echo "ok   $(basename "$u") $s"; else fail "$(basename "$u") scores $s > $MAX"; fi
done
# Every service unit of the stage was rated.
n="$(ls "$UNITDIR"/*.service | wc -l)"
[ "$n" -eq 6 ] || fail "expected 6 service units, found $n: add the new one to this test"
[ "$FAILED" -eq 0 ] && echo PASS || exit 1
