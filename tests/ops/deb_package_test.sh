#!/usr/bin/env bash
# deb_package_test.sh BUILD OUT VERSION: CPack builds the .deb of the build tree BUILD (cpack -G DEB,
# packages into OUT), and the package holds a complete installation: unpacked with dpkg-deb -x into
# a staging root, the executables are executable, the units are in /lib/systemd/system and name
# /usr/bin binaries and /etc/phm files that the package ships, the default configuration is in
# /etc/phm and every file there is a dpkg conffile, the control fields are filled in, no path of
# the build machine leaked into it, and `systemd-analyze verify --root` accepts the units in it.
set -uo pipefail
BUILD="$1"; OUT="$2"; VERSION="$3"
FAILED=0
fail() { echo "FAIL: $*" >&2; FAILED=1; }
t0=$(date +%s.%N)

rm -rf "$OUT"; mkdir -p "$OUT"
if ! (cd "$BUILD" && cpack -G DEB -B "$OUT" --config "$BUILD/CPackConfig.cmake") >"$OUT/cpack.log" 2>&1; then
  cat "$OUT/cpack.log" >&2; echo "FAIL: cpack" >&2; exit 1
fi
t1=$(date +%s.%N)
DEB="$(ls "$OUT"/*.deb 2>/dev/null | head -1)"
[ -f "$DEB" ] || { echo "FAIL: no .deb in $OUT" >&2; exit 1; }
echo "package: $(basename "$DEB") ($(du -k "$DEB" | cut -f1) KiB)"
[ "$(basename "$DEB")" = "phm_${VERSION}_$(dpkg --print-architecture).deb" ] || fail "file name $(basename "$DEB")"

# Control fields.
field() { dpkg-deb -f "$DEB" "$1"; }
[ "$(field Package)" = phm ] || fail "Package: $(field Package)"
[ "$(field Version)" = "$VERSION" ] || fail "Version: $(field Version)"
[ "$(field Architecture)" = "$(dpkg --print-architecture)" ] || fail "Architecture: $(field Architecture)"
[[ "$(field Maintainer)" =~ ^.+\ \<.+@.+\>$ ]] || fail "Maintainer: '$(field Maintainer)'"
[ -n "$(field Description)" ] || fail "no Description"
[ "$(field Description | wc -l)" -ge 3 ] || fail "no long description"
DEPENDS="$(field Depends)"
echo "Depends: $DEPENDS"
for d in libddsc0debian systemd libspdlog libsqlite3 libsystemd0; do
  [[ "$DEPENDS" == *"$d"* ]] || fail "Depends lacks $d"
done

# Control archive: maintainer scripts executable, conffiles.
dpkg-deb -e "$DEB" "$OUT/control"
for s in postinst prerm postrm; do [ -x "$OUT/control/$s" ] || fail "control/$s missing or not executable"; done
sh -n "$OUT/control/postinst" || fail "postinst does not parse"
grep -q 'systemd-sysusers' "$OUT/control/postinst" || fail "postinst does not create the phm user"

# Files.
ROOT="$OUT/root"
dpkg-deb -x "$DEB" "$ROOT"
for b in phm-ema-sim phm-sequencer phm-feature phm-anomaly phm-prognostics phm-watch phm-dashboard phm-probe phm-security; do
  [ -f "$ROOT/usr/bin/$b" ] && [ -x "$ROOT/usr/bin/$b" ] || fail "/usr/bin/$b missing or not executable"
done
for u in phm-ema-sim@.service phm-sequencer.service phm-feature.service phm-anomaly.service phm-prognostics.service phm-dashboard.service phm.target; do
  [ -f "$ROOT/lib/systemd/system/$u" ] || fail "/lib/systemd/system/$u missing"
done
for c in cyclone.xml phm.env feature.json anomaly.json prognostics.json dashboard.json sequencer.env ema-sim/ema_l1.env ema-sim/ema_l2.env; do
  [ -f "$ROOT/etc/phm/$c" ] || fail "/etc/phm/$c missing"
done
for f in usr/share/phm/dds/cyclone-loopback.xml usr/share/phm/scenarios/demo.scn usr/lib/sysusers.d/phm.conf \
         usr/share/doc/phm/operations.md; do
  [ -f "$ROOT/$f" ] || fail "/$f missing"
done
# Every file under /etc is a conffile and every conffile is in the package.
(cd "$ROOT" && find etc -type f | sed 's|^|/|' | sort) >"$OUT/etc-files"
sort "$OUT/control/conffiles" >"$OUT/conffiles"
diff "$OUT/etc-files" "$OUT/conffiles" >&2 || fail "conffiles and /etc differ (< in the package, > listed)"
# Owned by root in the archive.
dpkg-deb -c "$DEB" | awk '$2 != "root/root" { bad = 1; print } END { exit bad }' >&2 || fail "files not owned by root/root"

# The units name the package's own paths: /usr/bin binaries in the package, /etc/phm files in it.
for u in "$ROOT"/lib/systemd/system/*.service; do
  exe="$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$u")"
  case "$exe" in /usr/bin/phm-*) [ -x "$ROOT$exe" ] || fail "$(basename "$u"): $exe not in the package" ;;
                 *) fail "$(basename "$u"): ExecStart '$exe' is not /usr/bin/phm-*" ;; esac
  for p in $(grep -v '^#' "$u" | grep -o '/etc/phm/[A-Za-z0-9_./%-]*' | sed 's/%i/ema_l1/g' | sort -u); do
    case "$p" in /etc/phm/feature.env|/etc/phm/anomaly.env|/etc/phm/prognostics.env|/etc/phm/dashboard.env|/etc/phm/security/*) continue ;; esac
    [ -e "$ROOT$p" ] || fail "$(basename "$u") names $p, which the package does not ship"
  done
done
# Nothing of the build machine (build tree, CPack staging) inside.
if grep -rIl -e "$BUILD" -e "_CPack_Packages" "$ROOT/etc" "$ROOT/lib" "$ROOT/usr/share" "$ROOT/usr/lib" >&2; then
  fail "build-machine paths in the package"
fi

# systemd-analyze verify inside the unpacked root (plus the host's targets the units order against).
VROOT="$OUT/verify-root"
cp -a "$ROOT" "$VROOT"
cp -n /lib/systemd/system/*.target "$VROOT/lib/systemd/system/" 2>/dev/null
err="$(cd "$OUT" && systemd-analyze verify --root="$VROOT" --man=no phm-feature.service phm-anomaly.service \
       phm-prognostics.service phm-sequencer.service phm-ema-sim@ema_l1.service phm-dashboard.service phm.target 2>&1 >/dev/null)"; rc=$?
[ "$rc" -eq 0 ] && [ -z "$err" ] || { printf '%s\n' "$err" >&2; fail "systemd-analyze verify --root (rc $rc)"; }

awk -v a="$t0" -v b="$t1" -v c="$(date +%s.%N)" 'BEGIN { printf "cpack %.1f s, checks %.1f s\n", b - a, c - b }'
[ "$FAILED" -eq 0 ] && echo PASS || exit 1
