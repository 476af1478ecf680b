#!/usr/bin/env bash
# install_layout_test.sh BUILD STAGE DOMAIN: `cmake --install BUILD --prefix STAGE` lays out what an
# installation needs, every path the units and default configuration name exists in it, and the
# installed services accept the installed default configuration (they become ACTIVE on the bus).
# STAGE is kept for ops_units_verify and ops_units_security (fixture ops_stage).
set -uo pipefail
BUILD="$1"; STAGE="$2"; DOMAIN="$3"
FAILED=0
fail() { echo "FAIL: $*" >&2; FAILED=1; }
t0=$(date +%s.%N)

rm -rf "$STAGE"
if ! cmake --install "$BUILD" --prefix "$STAGE" >"$STAGE.log" 2>&1; then
  cat "$STAGE.log" >&2; echo "FAIL: cmake --install" >&2; exit 1
fi

for b in phm-ema-sim phm-sequencer phm-feature phm-anomaly phm-prognostics phm-watch phm-dashboard phm-probe phm-security; do
  [ -f "$STAGE/bin/$b" ] && [ -x "$STAGE/bin/$b" ] || fail "bin/$b missing or not executable"
done
UNITS="phm-ema-sim@.service phm-sequencer.service phm-feature.service phm-anomaly.service phm-prognostics.service phm-dashboard.service phm.target"
for u in $UNITS; do [ -f "$STAGE/lib/systemd/system/$u" ] || fail "lib/systemd/system/$u missing"; done
[ "$(ls "$STAGE/lib/systemd/system" | wc -l)" -eq 7 ] || fail "unexpected files in lib/systemd/system: $(ls "$STAGE/lib/systemd/system")"
for c in cyclone.xml phm.env feature.json anomaly.json prognostics.json dashboard.json sequencer.env ema-sim/ema_l1.env ema-sim/ema_l2.env; do
  [ -f "$STAGE/etc/phm/$c" ] || fail "etc/phm/$c missing"
done
for d in share/phm/dds/cyclone-loopback.xml share/phm/scenarios/demo.scn lib/sysusers.d/phm.conf share/doc/phm/operations.md; do
  [ -f "$STAGE/$d" ] || fail "$d missing"
done
cmp -s "$STAGE/etc/phm/cyclone.xml" "$(dirname "$0")/../../deploy/dds/cyclone-loopback.xml" || fail "etc/phm/cyclone.xml is not the loopback config"
grep -q '^u phm ' "$STAGE/lib/sysusers.d/phm.conf" || fail "sysusers.d entry does not create user phm"

# The units: no placeholder left, the contract of issue 8 in every service unit.
for u in $UNITS; do
  f="$STAGE/lib/systemd/system/$u"
  grep -n '@[A-Z_]*@' "$f" && fail "$u: unsubstituted placeholder"
done
for u in phm-ema-sim@.service phm-sequencer.service phm-feature.service phm-anomaly.service phm-prognostics.service \
         phm-dashboard.service; do
  f="$STAGE/lib/systemd/system/$u"
  # phm-dashboard keeps no state: no StateDirectory.
  [ "$u" = phm-dashboard.service ] || grep -qxF 'StateDirectory=phm' "$f" || fail "$u: no line 'StateDirectory=phm'"
  for want in 'Type=notify' 'NotifyAccess=main' 'Restart=on-failure' 'RestartPreventExitStatus=78' \
              'User=phm' 'NoNewPrivileges=yes' 'PrivateTmp=yes' 'ProtectSystem=strict' 'ProtectHome=yes' \
              'RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6 AF_NETLINK' 'SystemCallFilter=@system-service' \
              'CapabilityBoundingSet=' 'PartOf=phm.target' 'WantedBy=phm.target'; do
    grep -qxF "$want" "$f" || fail "$u: no line '$want'"
  done
  grep -qE '^WatchdogSec=[1-9][0-9]*s$' "$f" || fail "$u: no WatchdogSec"
  # Every absolute path it names exists in the stage (the template for actuator ema_l1).
  exe="$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$f")"
  [ -x "$exe" ] || fail "$u: ExecStart '$exe' is not an executable of the stage"
  case "$exe" in "$STAGE"/bin/*) ;; *) fail "$u: ExecStart '$exe' is not in the stage's bin/" ;; esac
  for p in $(sed -n 's/^ExecStart=//p' "$f" | tr ' ' '\n' | grep '^/' | sed 's/%i/ema_l1/g'); do
    case "$p" in /var/lib/phm) continue ;; esac
    [ -e "$p" ] || fail "$u: ExecStart names '$p', which does not exist"
  done
  for p in $(sed -n 's/^EnvironmentFile=\([^-].*\)/\1/p' "$f" | sed 's/%i/ema_l1/g'); do
    [ -f "$p" ] || fail "$u: required EnvironmentFile '$p' missing"
  done
  for p in $(sed -n 's/^Environment=//p' "$f" | tr ' ' '\n' | sed -n 's/^PHM_DDS_CONFIG=//p'); do
    [ -f "$p" ] || fail "$u: default PHM_DDS_CONFIG '$p' missing"
  done
done
grep -q '^Wants=phm-sequencer.service phm-feature.service phm-anomaly.service phm-prognostics.service$' \
  "$STAGE/lib/systemd/system/phm.target" || fail "phm.target does not want the four services"

# The env files name the stage's paths (the scenario exists), not the .deb's.
for e in "$STAGE"/etc/phm/ema-sim/*.env; do
  s="$(sed -n 's/^PHM_EMA_ARGS=.*--scenario \([^ ]*\).*/\1/p' "$e")"
  [ -n "$s" ] && [ -f "$s" ] || fail "$(basename "$e"): scenario '$s' does not exist"
done
grep -rqE '(^|[= ])(/usr/share/phm|/etc/phm)' "$STAGE/etc/phm"/*.env "$STAGE/etc/phm/ema-sim" && fail "an env file still names the .deb's paths"

# The installed services accept the installed default configuration: ACTIVE on the bus.
LOOP="file://$STAGE/share/phm/dds/cyclone-loopback.xml"
STATE="$STAGE/var-lib-phm"; mkdir -p "$STATE"
PIDS=()
for s in feature anomaly prognostics; do
  "$STAGE/bin/phm-$s" --config "$STAGE/etc/phm/$s.json" --state-dir "$STATE" --domain "$DOMAIN" \
    --dds-config "$LOOP" --instance "stage" --log-level warn >"$STAGE/$s.log" 2>&1 &
  PIDS+=("$!")
done
# The dashboard on a free port: 8080, its default, may be taken on a build machine.
"$STAGE/bin/phm-dashboard" --config "$STAGE/etc/phm/dashboard.json" --http-port 0 --domain "$DOMAIN" \
  --dds-config "$LOOP" --instance "stage" --log-level warn >"$STAGE/dashboard.log" 2>&1 &
PIDS+=("$!")
for s in feature anomaly prognostics dashboard; do
  if ! "$STAGE/bin/phm-probe" --domain "$DOMAIN" --dds-config "$LOOP" --log-level warn expect --topic phm_service_status \
       --timeout 15 --match "{\"service\":\"phm-$s\",\"instance\":\"stage\",\"state\":2}" >/dev/null 2>&1; then
    fail "phm-$s with etc/phm/$s.json never became ACTIVE"; cat "$STAGE/$s.log" >&2
  fi
done
for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
for i in "${!PIDS[@]}"; do
  wait "${PIDS[$i]}"; rc=$?
  [ "$rc" -eq 0 ] || fail "an installed service exited $rc on SIGTERM"
done

awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "install layout checked in %.1f s\n", b - a }'
[ "$FAILED" -eq 0 ] && echo "PASS" || exit 1
