#!/bin/sh
# install_test.sh BUILD_DIR SOURCE_DIR WORK_DIR CXX_COMPILER
#
# `cmake --install` of a built tree, checked as a user would use it:
# 1. into a prefix: the binaries, headers, data, the CMake package and the systemd unit, whose paths
#    are those of that prefix (not of the prefix the tree was configured with);
# 2. a staged install (DESTDIR) into /opt/hil: files under the stage, paths of /opt/hil in the unit;
# 3. a downstream project (downstream/) configured with find_package(hil) against the prefix, built
#    and run (it uses each installed library once);
# 4. the installed `hil` checks and runs an installed scenario, finding hil-plant and hil-controller
#    next to itself.
set -eu
build=$1 src=$2 work=$3 cxx=$4
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
step() { printf '== %s\n' "$*"; }
die() { printf 'FAIL: %s\n' "$*" >&2; exit 1; }

step "cmake --install --prefix $prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/hil bin/hil-plant bin/hil-controller \
         include/hil/dronecan/standard_types.hpp include/hil/control/params.hpp include/hil/plant/plant.hpp \
         lib/cmake/hil/hilConfig.cmake lib/cmake/hil/hilConfigVersion.cmake lib/cmake/hil/hilTargets.cmake \
         share/hil/scenarios/fig8_wall_contact.yaml share/hil/worlds/wall_contact.yaml \
         share/hil/params/pelican.yaml lib/systemd/system/hil-controller.service; do
  [ -e "$prefix/$f" ] || die "not installed: $f"
done
unit=$prefix/lib/systemd/system/hil-controller.service
grep -q "^ExecStart=$prefix/bin/hil-controller " "$unit" || die "unit's ExecStart is not $prefix/bin/hil-controller: $(grep ExecStart "$unit")"
grep -q "start from $prefix/share/hil/params/pelican.yaml" "$unit" || die "unit names another parameter file"
! grep -q '@' "$unit" || die "unit has an unreplaced @VARIABLE@: $(grep '@' "$unit")"
"$prefix/bin/hil-controller" --version > "$work/version.txt" || die "installed hil-controller --version failed"

step "DESTDIR=$work/stage cmake --install --prefix /opt/hil"
DESTDIR=$work/stage cmake --install "$build" --prefix /opt/hil > "$work/stage.log"
sunit=$work/stage/opt/hil/lib/systemd/system/hil-controller.service
[ -f "$sunit" ] || die "staged unit missing: $sunit"
grep -q '^ExecStart=/opt/hil/bin/hil-controller ' "$sunit" || die "staged unit's ExecStart: $(grep ExecStart "$sunit")"
[ -x "$work/stage/opt/hil/bin/hil" ] || die "staged hil missing"
[ ! -e /opt/hil/lib/systemd/system/hil-controller.service ] || [ -n "${HIL_INSTALL_TEST_OPT_OK:-}" ] ||
  die "a staged install wrote outside DESTDIR (/opt/hil exists)"

step "downstream project: find_package(hil)"
cmake -S "$src/tests/install/downstream" -B "$work/downstream" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release > "$work/downstream-configure.log" 2>&1 ||
  { cat "$work/downstream-configure.log"; die "downstream configure"; }
cmake --build "$work/downstream" > "$work/downstream-build.log" 2>&1 ||
  { cat "$work/downstream-build.log"; die "downstream build"; }
"$work/downstream/downstream" || die "downstream program"

step "installed hil: check and run an installed scenario"
"$prefix/bin/hil" check "$prefix/share/hil/scenarios/fig8_wall_contact.yaml" > "$work/check.log" 2>&1 ||
  { cat "$work/check.log"; die "installed hil check"; }
# hover.yaml cut to 6 s, its expectations replaced by one of that span: the vehicle has climbed to
# within 2 cm of its 1 m hover point by t = 5 s (as hover.yaml itself expects from t = 5 s on).
sed '/^expect:/,$d; s/^duration_s: .*/duration_s: 6/' "$prefix/share/hil/scenarios/hover.yaml" > "$work/hover_short.yaml"
grep -q '^duration_s: 6$' "$work/hover_short.yaml" || die "hover.yaml has no top-level duration_s"
cat >> "$work/hover_short.yaml" <<'YAML'
expect:
  - name: climbed to the hover point
    metric: p_z_m
    stat: max
    window_s: [5, 6]
    max: -0.98
YAML
rc=0
env -i PATH=/usr/bin:/bin "$prefix/bin/hil" run "$work/hover_short.yaml" --out "$work/run" > "$work/run.log" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || { cat "$work/run.log"; die "installed hil run exited $rc"; }
[ -s "$work/run/bus.log" ] || { cat "$work/run.log"; die "installed hil run wrote no bus.log"; }
grep -q '"hil-plant"' "$work/run/result.json" || die "result.json names no hil-plant"
echo "install test passed"
