#!/usr/bin/env bash
# units_verify_test.sh STAGE: `systemd-analyze verify` accepts every installed unit (of the staging
# install made by ops_install_layout; ExecStart names its binaries): exit 0 and NOTHING on stderr,
# since verify exits 0 on parse errors (unknown keys, bad values) and only reports them there. The
# template is verified as itself and as the instance phm-ema-sim@ema_l1. First, a self-check: a unit
# with an unknown key and a missing binary must produce stderr, or this test could not fail.
set -uo pipefail
STAGE="$1"
UNITDIR="$STAGE/lib/systemd/system"
SCRATCH="$(mktemp -d)"; trap 'rm -rf "$SCRATCH"' EXIT
FAILED=0
fail() { echo "FAIL: $*" >&2; FAILED=1; }

verify() {  # $@: unit files; prints stderr, returns 0 only when rc 0 and stderr empty
  local err rc
  err="$(cd "$SCRATCH" && systemd-analyze verify --man=no "$@" 2>&1 >/dev/null)"; rc=$?
  [ -n "$err" ] && printf '%s\n' "$err" >&2
  [ "$rc" -eq 0 ] && [ -z "$err" ]
}

# Self-check on a broken copy.
mkdir -p "$SCRATCH/broken"
cp "$UNITDIR/phm-feature.service" "$UNITDIR/phm.target" "$SCRATCH/broken/"
sed -i 's|^WatchdogSec=|BogusKey=1\nWatchdogSec=|; s|^ExecStart=[^ ]*|ExecStart=/nonexistent/phm-feature|' "$SCRATCH/broken/phm-feature.service"
if verify "$SCRATCH/broken/phm-feature.service" 2>/dev/null; then
  fail "self-check: verify reported nothing for a broken unit"
fi

t0=$(date +%s.%N)
for u in phm-ema-sim@.service phm-ema-sim@ema_l1.service phm-sequencer.service phm-feature.service \
         phm-anomaly.service phm-prognostics.service phm-dashboard.service phm.target; do
  if verify "$UNITDIR/$u"; then echo "ok   $u"; else fail "systemd-analyze verify $u"; fi
done
# All together, as systemd loads them.
verify "$UNITDIR"/phm*.service "$UNITDIR/phm.target" || fail "systemd-analyze verify of all units"
awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "verified in %.1f s\n", b - a }'
[ "$FAILED" -eq 0 ] && echo PASS || exit 1
