#!/usr/bin/env bash
# Every executable reads its --config file and refuses, with exit 78 and a message naming the key (and the
# nearest known one), what it does not know; the same for the command line. Nothing here reaches DDS: a
# configuration error ends the process before its participant exists.
#   config_refuses_unknown_test.sh BIN_DIR WORK_DIR EXE...
set -uo pipefail
bin=$1 work=$2
shift 2
mkdir -p "$work"
fail=0

# expect EXE EXPECTED_RC PATTERN ARGS...: runs EXE ARGS, checks its exit code and that stderr matches PATTERN.
expect() {
  local exe=$1 rc_want=$2 pattern=$3
  shift 3
  local err rc
  err=$("$bin/$exe" "$@" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" != "$rc_want" ] || ! grep -qF -- "$pattern" <<<"$err"; then
    echo "FAIL: $exe $* -> exit $rc (want $rc_want), stderr: $err (want: $pattern)"
    fail=1
  else
    echo "ok: $exe $*: exit $rc: $pattern"
  fi
}

printf '{"domain": 7, "log_levl": "debug"}\n' >"$work/typo.json"
printf '{"domain": 233}\n' >"$work/range.json"
printf '{"domain": 7,\n' >"$work/broken.json"
printf '[1, 2]\n' >"$work/array.json"
for exe in "$@"; do
  # The file is read (a value out of range in it is refused), by every executable.
  expect "$exe" 78 "configuration key 'domain' must be in 0 … 232, not 233" --config "$work/range.json"
  # An unknown key is refused with the nearest known one.
  expect "$exe" 78 "unknown configuration key 'log_levl' (did you mean 'log_level'?)" --config "$work/typo.json"
  expect "$exe" 78 "is not a JSON object" --config "$work/array.json"
  expect "$exe" 78 "broken.json" --config "$work/broken.json"
  expect "$exe" 78 "cannot open configuration file" --config "$work/missing.json"
  # The command line goes through the same read and check.
  expect "$exe" 78 "unknown command-line key 'domian' (did you mean 'domain'?)" --set domian=3
  expect "$exe" 78 "configuration key 'domain' must be an integer" --domain x
  expect "$exe" 78 "configuration key 'log_level' must be one of" --log-level loud
  # The key table is there, and --help still exits 0.
  expect "$exe" 0 "" --config-keys
  if ! "$bin/$exe" --config-keys | grep -qF '| `domain` | `--domain` | integer | `0` | 0 … 232 |'; then
    echo "FAIL: $exe --config-keys has no domain row"
    fail=1
  fi
  expect "$exe" 0 "" --help
done

# The issue's new user (issue 26): two typos, both named, and no start on the defaults.
printf '{"feature": "fv", "max_queued_sampels": 5, "detectr": {"kind": "pf"}}\n' >"$work/anomaly_typos.json"
expect phm-anomaly 78 "'detectr' (did you mean 'detector'?), 'max_queued_sampels' (did you mean 'max_queued_samples'?)" \
  --config "$work/anomaly_typos.json"
# Inside an object, the same; and a service's own rule between keys.
expect phm-anomaly 78 "unknown configuration key 'detector.kindd' (did you mean 'detector.kind'?)" --set detector.kindd=pf
expect phm-prognostics 78 "unknown configuration key 'prognoser.particle_cuont' (did you mean 'prognoser.particle_count'?)" \
  --set prognoser.particle_cuont=100
expect phm-prognostics 78 "'feature' must be a feature name" --feature f9
expect phm-sequencer 78 "'actuators' must be two different ids" --actuators a a
expect phm-sequencer 78 "'rate' must be 'max' or a positive number" --rate fast
expect phm-ema-sim 78 "actuator and surface are required" --domain 7
expect phm-ema-sim 78 "'plant' must be one of" --actuator a --surface s --plant quick
expect phm-feature 78 "'min_samples' must be at least 2 and at most max_samples" --set min_samples=1
expect phm-dashboard 78 "'http_port' must be in 0 … 65535" --http-port 70000
exit $fail
