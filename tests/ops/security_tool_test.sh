#!/usr/bin/env bash
# security_tool_test.sh TOOL OUT: deploy/security/phm-security makes what it promises, checked with
# openssl: a CA; per participant an identity the CA signed with CN=name, a private key only its
# owner can read, a permissions document signed by the CA whose grant names that subject, and a
# Cyclone config that is the loopback config plus a Security section naming that participant's
# files; a governance document signed by the CA that refuses unauthenticated participants and
# encrypts discovery, liveliness, metadata and data. `add` issues more participants with the same CA;
# bad usage exits 2 and changes nothing. (What Cyclone does with these files: ops_security_permissions
# and ops_dds_security.)
set -uo pipefail
TOOL="$1"; OUT="$2"
BASE="$(dirname "$TOOL")/../dds/cyclone-loopback.xml"
FAILED=0
fail() { echo "FAIL: $*" >&2; FAILED=1; }
rm -rf "$OUT"; mkdir -p "$OUT"
D="$OUT/creds"

"$TOOL" init --out "$D" --participants ema_l1 sequencer dashboard >"$OUT/init.log" 2>&1 || { cat "$OUT/init.log" >&2; exit 1; }
[ "$(stat -c %a "$D/ca")" = 700 ] || fail "ca/ is not 0700"
[ "$(stat -c %a "$D/ca/ca_key.pem")" = 600 ] || fail "ca_key.pem is not 0600"
openssl x509 -in "$D/ca/ca.pem" -noout -ext basicConstraints 2>/dev/null | grep -q 'CA:TRUE' || fail "ca.pem is not a CA"

smime_verify() {  # $1: p7s, $2: CA -> prints the signed content
  openssl smime -verify -in "$1" -CAfile "$2" -text 2>/dev/null | tr -d '\r'
}
GOV="$(smime_verify "$D/ca/governance.p7s" "$D/ca/ca.pem")" || fail "governance signature does not verify"
for want in '<allow_unauthenticated_participants>false</allow_unauthenticated_participants>' \
            '<enable_join_access_control>true</enable_join_access_control>' \
            '<discovery_protection_kind>ENCRYPT</discovery_protection_kind>' \
            '<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>' \
            '<enable_read_access_control>true</enable_read_access_control>' \
            '<enable_write_access_control>true</enable_write_access_control>' \
            '<metadata_protection_kind>ENCRYPT</metadata_protection_kind>' \
            '<data_protection_kind>ENCRYPT</data_protection_kind>'; do
  grep -qF "$want" <<<"$GOV" || fail "governance lacks $want"
done

check_participant() {  # $1: dir, $2: name
  local d="$1/$2" n="$2"
  for f in ca.pem governance.p7s identity.pem identity_key.pem permissions.xml permissions.p7s cyclone.xml; do
    [ -f "$d/$f" ] || fail "$n: $f missing"
  done
  [ "$(stat -c %a "$d/identity_key.pem")" = 600 ] || fail "$n: identity_key.pem is not 0600"
  openssl verify -CAfile "$1/ca/ca.pem" "$d/identity.pem" >/dev/null 2>&1 || fail "$n: identity not signed by the CA"
  openssl x509 -in "$d/identity.pem" -noout -subject -nameopt RFC2253 | grep -qx "subject=CN=$n,O=phm" \
    || fail "$n: identity subject is $(openssl x509 -in "$d/identity.pem" -noout -subject)"
  # The key belongs to the certificate.
  [ "$(openssl pkey -in "$d/identity_key.pem" -pubout 2>/dev/null)" = "$(openssl x509 -in "$d/identity.pem" -noout -pubkey)" ] \
    || fail "$n: key and certificate do not match"
  local perm; perm="$(smime_verify "$d/permissions.p7s" "$1/ca/ca.pem")" || fail "$n: permissions signature does not verify"
  diff <(printf '%s\n' "$perm" | sed '/^$/d') <(sed '/^$/d' "$d/permissions.xml") >/dev/null || fail "$n: signed permissions differ from permissions.xml"
  grep -qF "<subject_name>CN=$n,O=phm</subject_name>" <<<"$perm" || fail "$n: grant is not for CN=$n,O=phm"
  grep -qF '<default>DENY</default>' <<<"$perm" || fail "$n: default is not DENY"
  cmp -s "$d/governance.p7s" "$1/ca/governance.p7s" || fail "$n: governance copy differs"
  # cyclone.xml = the loopback config + one Security section naming this participant's files.
  diff <(sed '/<!-- DDS Security for participant/,/<\/Security>/d' "$d/cyclone.xml") "$BASE" >/dev/null \
    || fail "$n: cyclone.xml is not the loopback config plus a Security section"
  for f in ca.pem identity.pem identity_key.pem governance.p7s permissions.p7s; do
    grep -qF "file:$d/$f<" "$d/cyclone.xml" || fail "$n: cyclone.xml does not name $d/$f"
  done
  grep -qF 'path="dds_security_auth"' "$d/cyclone.xml" && grep -qF 'path="dds_security_ac"' "$d/cyclone.xml" \
    && grep -qF 'path="dds_security_crypto"' "$d/cyclone.xml" || fail "$n: cyclone.xml does not load the three plugins"
}
for n in ema_l1 sequencer dashboard; do check_participant "$D" "$n"; done
# A dashboard's permissions have no publish rule at all.
grep -q '<publish>' "$D/dashboard/permissions.xml" && fail "dashboard permissions publish something"

# add: the same CA signs a new participant; existing ones stay untouched.
sum_before="$(cat "$D"/ca/ca.pem "$D"/ema_l1/identity.pem | md5sum)"
"$TOOL" add --out "$D" --participants feature >"$OUT/add.log" 2>&1 || { cat "$OUT/add.log" >&2; fail "add"; }
check_participant "$D" feature
[ "$sum_before" = "$(cat "$D"/ca/ca.pem "$D"/ema_l1/identity.pem | md5sum)" ] || fail "add changed the CA or another identity"

# --installed-as: the configs name the target host's paths.
"$TOOL" init --out "$OUT/target" --participants anomaly --installed-as /etc/phm/security >"$OUT/target.log" 2>&1 || fail "init --installed-as"
grep -qF 'file:/etc/phm/security/anomaly/permissions.p7s<' "$OUT/target/anomaly/cyclone.xml" || fail "--installed-as not applied"

# Refusals: exit 2 for bad usage (nothing written), 1 for an existing CA or participant.
expect_rc() {  # $1: rc, rest: command
  local want="$1"; shift
  "$@" >/dev/null 2>&1; local rc=$?
  [ "$rc" -eq "$want" ] || fail "'$*' exited $rc, not $want"
}
expect_rc 2 "$TOOL" init --out "$OUT/bad1" --participants nobody
expect_rc 2 "$TOOL" init --out "$OUT/bad2" --participants feature feature
expect_rc 2 "$TOOL" init --out "$OUT/bad3" --participants 'bad name'
expect_rc 2 "$TOOL" init --out "$OUT/bad4" --participants feature --domains 0-232
expect_rc 2 "$TOOL" init --participants feature
expect_rc 2 "$TOOL" frobnicate
for b in bad1 bad2 bad3 bad4; do [ ! -e "$OUT/$b" ] || fail "a refused init wrote $OUT/$b"; done
expect_rc 1 "$TOOL" init --out "$D" --participants anomaly
expect_rc 1 "$TOOL" add --out "$D" --participants feature
expect_rc 1 "$TOOL" add --out "$OUT/nothing-here" --participants feature
# roles lists every role of the mapping.
[ "$("$TOOL" roles | wc -l)" -eq 9 ] || fail "roles does not list 9 roles"

[ "$FAILED" -eq 0 ] && echo PASS || exit 1
