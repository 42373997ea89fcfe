#!/bin/sh
# ctest entry package.deb: builds the Debian package from this build tree (cpack),
# unpacks it into a scratch root with dpkg -x and checks what a user gets: the
# files, the control data (dependencies, conffiles, maintainer scripts), that the
# installed quadtrackd accepts the installed config and reports the project
# version, and systemd-analyze on the installed units (verify; security exposure
# at most the threshold below).
# usage: check-deb.sh BUILD_DIR WORK_DIR VERSION
set -eu
build=$1
work=$2
version=$3
# systemd-analyze security's overall exposure (printed 0.0-10.0, lower is better;
# --threshold counts tenths) may not rise above 2.0. It is 1.2 on Debian 12
# (systemd 252): see systemd/README.md.
max_exposure_tenths=20

fail() {
  echo "FAIL: $*"
  exit 1
}
skip() {
  echo "SKIPPED: $*"
  exit 77
}
for tool in cpack dpkg-deb dpkg-shlibdeps; do
  command -v "$tool" >/dev/null 2>&1 || skip "$tool is not installed (Debian packages cmake, dpkg-dev)"
done

rm -rf "$work"
mkdir -p "$work"
# -B: the package and CPack's staging go to the scratch folder, not build/.
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/out" >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log"; fail "cpack failed"; }
deb=$(ls "$work"/out/quadtrack_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || { cat "$work/cpack.log"; fail "cpack wrote no quadtrack_*.deb"; }
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"
case $(basename "$deb") in
  "quadtrack_${version}-1_"*.deb) ;;
  *) fail "$(basename "$deb") does not carry the project version $version" ;;
esac

# Control data.
dpkg-deb -f "$deb" Version | grep -qx "${version}-1" || fail "Version is not ${version}-1"
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for dep in adduser python3 python3-numpy libc6 libstdc++6 libspdlog libyaml-cpp libpcap; do
  echo "$depends" | grep -q "$dep" || fail "Depends lacks $dep"
done
mkdir -p "$work/control"
dpkg-deb -e "$deb" "$work/control"
grep -qx "/etc/quadtrack/quadtrack.yaml" "$work/control/conffiles" ||
  fail "/etc/quadtrack/quadtrack.yaml is not a conffile"
for script in postinst prerm postrm; do
  [ -x "$work/control/$script" ] || fail "$script missing or not executable"
  sh -n "$work/control/$script" || fail "$script is not valid sh"
done
# (continuation lines joined first)
sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$work/control/postinst" |
  grep -q "adduser .*--system .*--group .*quadtrack" ||
  fail "postinst does not create the quadtrack system user and group"
# The units are enabled only on request: no maintainer script enables or starts one
# (comments, which say how to, aside).
if cat "$work/control/postinst" "$work/control/prerm" "$work/control/postrm" | grep -v "^[[:space:]]*#" |
   grep -Eq "systemctl +(--[a-z]+ +)*(enable|start|restart)|deb-systemd-helper +enable|deb-systemd-invoke +start"; then
  fail "a maintainer script enables or starts a unit"
fi

# The files.
root=$work/root
dpkg -x "$deb" "$root"
for f in usr/bin/quadtrackd usr/bin/quadtrackctl usr/bin/quadtrack-sim usr/bin/quadtrack-inspect usr/bin/quadtrack-replay \
         usr/bin/quadtrack-tune usr/bin/quadtrack-identify usr/bin/quadtrack-plot; do
  [ -x "$root/$f" ] || fail "/$f missing or not executable"
done
unitdir=$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || echo /lib/systemd/system)
for f in etc/quadtrack/quadtrack.yaml "${unitdir#/}/quadtrackd.service" "${unitdir#/}/quadtrackd@.service" \
         usr/share/quadtrack/config/default.yaml usr/share/quadtrack/config/square-tpc.yaml \
         usr/share/quadtrack/config/sim.yaml usr/share/doc/quadtrack/README.md \
         usr/share/doc/quadtrack/config.md usr/share/quadtrack/python/quadtrack_process.py; do
  [ -f "$root/$f" ] || fail "/$f missing"
done
for unit in quadtrackd.service quadtrackd@.service; do
  grep -q "^ExecStart=/usr/bin/quadtrackd " "$root$unitdir/$unit" ||
    fail "$unit does not start /usr/bin/quadtrackd"
done
# Scripts run by the Python that has numpy and matplotlib (Debian's).
for f in quadtrack-tune quadtrack-identify quadtrack-plot; do
  head -1 "$root/usr/bin/$f" | grep -qx "#!/usr/bin/python3" || fail "$f does not start with #!/usr/bin/python3"
done

# The installed programs run (their libraries are the declared dependencies').
"$root/usr/bin/quadtrackd" --version | grep -q "^quadtrackd $version" ||
  fail "quadtrackd --version does not say $version: $("$root/usr/bin/quadtrackd" --version)"
"$root/usr/bin/quadtrackd" --config "$root/etc/quadtrack/quadtrack.yaml" --check-config ||
  fail "the installed quadtrackd refuses the installed /etc/quadtrack/quadtrack.yaml"
# The multi-drone form the docs give: a per-drone file extending the site config.
printf 'extends: quadtrack.yaml\ndrone: {host: 192.168.1.11}\nmocap: {tracker: drone2@10.0.0.2:3883}\n' \
  >"$root/etc/quadtrack/drone2.yaml"
"$root/usr/bin/quadtrackd" --config "$root/etc/quadtrack/drone2.yaml" --check-config ||
  fail "the installed quadtrackd refuses a drone file extending quadtrack.yaml"
"$root/usr/bin/quadtrackd" --config "$root/usr/share/quadtrack/config/sim.yaml" --check-config ||
  fail "the installed quadtrackd refuses the installed sim.yaml"
"$root/usr/bin/quadtrack-sim" run --config "$root/usr/share/quadtrack/config/square-tpc.yaml" \
  --duration 2 >"$work/sim.json" || fail "the installed quadtrack-sim run fails"
grep -q '"rms_d_m"' "$work/sim.json" || fail "quadtrack-sim run printed no summary"
/usr/bin/python3 "$root/usr/bin/quadtrack-tune" --help >/dev/null || fail "quadtrack-tune --help fails"
# The installed quadtrack-tune on a flight without TPC: it imports the installed
# quadtrack_process and predicts with the installed quadtrack-sim's tpc (beside it).
"$root/usr/bin/quadtrack-sim" run --config "$root/usr/share/quadtrack/config/square.yaml" \
  --set control.tpc.enabled=false --duration 12 --out "$work/square.csv" >/dev/null ||
  fail "the installed quadtrack-sim run --out fails"
/usr/bin/python3 "$root/usr/bin/quadtrack-tune" "$work/square.csv" \
  --quadtrackd "$root/usr/bin/quadtrackd" >"$work/tune.json" 2>"$work/tune.err" ||
  fail "the installed quadtrack-tune fails on a flight: $(cat "$work/tune.err")"
grep -q '"kp"' "$work/tune.json" || fail "the installed quadtrack-tune proposed no gains"
echo "quadtrack-tune (installed): $(cat "$work/tune.json")"
/usr/bin/python3 "$root/usr/bin/quadtrack-identify" --help >/dev/null || fail "quadtrack-identify --help fails"

# The installed units, as systemd reads them.
if ! command -v systemd-analyze >/dev/null 2>&1; then
  skip "systemd-analyze is not installed (Debian package systemd); the package itself is fine"
fi
for unit in quadtrackd.service quadtrackd@.service; do
  sed -i "s#/usr/bin/quadtrackd#$root/usr/bin/quadtrackd#g" "$root$unitdir/$unit"
done
(cd "$root$unitdir" && systemd-analyze verify --man=no ./quadtrackd.service ./quadtrackd@drone1.service) \
  >"$work/verify.log" 2>&1 || { cat "$work/verify.log"; fail "systemd-analyze verify"; }
if grep -q "quadtrackd" "$work/verify.log"; then
  cat "$work/verify.log"
  fail "systemd-analyze verify reports findings for the units"
fi
for unit in quadtrackd.service quadtrackd@drone1.service; do
  status=0
  (cd "$root$unitdir" && systemd-analyze security --offline=true --threshold=$max_exposure_tenths \
    "./$unit") >"$work/security-$unit.log" 2>&1 || status=$?
  score=$(grep -o "Overall exposure level for .*" "$work/security-$unit.log" || true)
  echo "systemd-analyze security $unit: $score"
  [ -n "$score" ] || { cat "$work/security-$unit.log"; fail "no exposure level for $unit"; }
  [ "$status" -eq 0 ] || fail "$unit: exposure above $max_exposure_tenths tenths"
done
echo "package.deb: ok"
