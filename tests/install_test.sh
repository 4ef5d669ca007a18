#!/usr/bin/env bash
# The installed package, end to end (CTest: install_consumer, registered in
# cmake/install.cmake):
#   1. `cmake --install BUILD --prefix STAGE`, then the tree is moved to PREFIX
#      (the package must be relocatable) and its layout is checked;
#   2. tests/consumer is configured against PREFIX (CMAKE_PREFIX_PATH only),
#      built and run; a core-only configure must not need the other components;
#   3. the installed `tvcbf` runs a planar and an arm scenario from
#      PREFIX/share/tvcbf/scenarios, from an unrelated working directory;
#   4. if the Python package was installed, /usr/bin/python3 imports it from
#      PREFIX with PYTHONPATH.
#
# Usage: install_test.sh CMAKE BUILD_DIR WORK_DIR CONSUMER_SRC GENERATOR CXX BUILD_TYPE PYTHONDIR SANITIZE(0|1)
set -euo pipefail
[ $# -eq 10 ] || { echo "usage: $0 CMAKE BUILD_DIR WORK_DIR CONSUMER_SRC GENERATOR CXX BUILD_TYPE PYTHONDIR SANITIZE MUJOCO" >&2; exit 2; }
cmake=$1 build=$2 work=$3 consumer=$4 generator=$5 cxx=$6 build_type=$7 pythondir=$8 sanitize=$9 mujoco=${10}
python=/usr/bin/python3

fail() { echo "FAIL: $*" >&2; exit 1; }
step() { echo "== $*"; }

rm -rf "$work"
mkdir -p "$work"
stage=$work/stage
prefix=$work/prefix

step "install $build -> $stage, moved to $prefix"
"$cmake" --install "$build" --prefix "$stage" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
mv "$stage" "$prefix"

step "layout"
libdir=
for d in lib lib64 lib/x86_64-linux-gnu; do
  [ -f "$prefix/$d/cmake/tvcbf/tvcbfConfig.cmake" ] && libdir=$d
done
[ -n "$libdir" ] || fail "no <libdir>/cmake/tvcbf/tvcbfConfig.cmake under $prefix"
for f in \
    include/tvcbf/collision/scaling.h include/tvcbf/filter/safety_filter.h include/tvcbf/sim/arm_sim.h \
    include/tvcbf/io/urdf_loader.h include/tvcbf/io/scenario_file.h include/tvcbf/command.h \
    include/tvcbf/sim/run.h include/tvcbf/common/check.h \
    "$libdir"/libtvcbf_geometry.a "$libdir"/libtvcbf_filter.a "$libdir"/libtvcbf_io.a "$libdir"/libtvcbf_sim.a \
    "$libdir"/libtvcbf_tool.a "$libdir"/cmake/tvcbf/tvcbf-io-targets.cmake \
    "$libdir"/cmake/tvcbf/tvcbfConfigVersion.cmake "$libdir"/cmake/tvcbf/tvcbf-core-targets.cmake \
    "$libdir"/cmake/tvcbf/tvcbf-tool-targets.cmake \
    bin/tvcbf share/tvcbf/scenarios/circles_tvcbf.yaml share/tvcbf/scenarios/fr3_board_top.yaml \
    share/tvcbf/models/fr3/fr3.urdf share/tvcbf/models/fr3/collision.yaml \
    share/doc/tvcbf/README.md share/doc/tvcbf/scenarios.md; do
  [ -f "$prefix/$f" ] || fail "not installed: $f"
done
[ -x "$prefix/bin/tvcbf" ] || fail "bin/tvcbf is not executable"
# No test helpers, no sources.
if find "$prefix/include" -path '*/test/*' -o -name '*.cc' | grep -q .; then
  fail "test headers or sources installed: $(find "$prefix/include" -path '*/test/*' -o -name '*.cc' | head -3)"
fi
# Relocatable: the package files name neither the source, the build nor the staging tree.
src_dir=$(cd "$consumer/../.." && pwd)
if grep -rlF -e "$src_dir/" -e "$build/" -e "$stage" "$prefix/$libdir/cmake/tvcbf"; then
  fail "the package files above name the source, build or staging directory"
fi

step "consumer: configure against $prefix"
consumer_args=(-G "$generator" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$build_type"
               -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
"$cmake" -S "$consumer" -B "$work/consumer" "${consumer_args[@]}" > "$work/consumer_configure.log" 2>&1 \
  || { cat "$work/consumer_configure.log"; fail "consumer configure"; }
grep -F "from $prefix/$libdir/cmake/tvcbf" "$work/consumer_configure.log" \
  || { cat "$work/consumer_configure.log"; fail "tvcbf was not found in $prefix"; }

step "consumer: core-only configure (COMPONENTS core)"
"$cmake" -S "$consumer" -B "$work/consumer_core" "${consumer_args[@]}" -DCONSUMER_CORE_ONLY=ON \
  > "$work/consumer_core_configure.log" 2>&1 || { cat "$work/consumer_core_configure.log"; fail "core-only configure"; }

step "consumer: build"
jobs=$(nproc 2> /dev/null || echo 1)
[ "$jobs" -gt 3 ] && jobs=3
"$cmake" --build "$work/consumer" -j "$jobs" > "$work/consumer_build.log" 2>&1 \
  || { cat "$work/consumer_build.log"; fail "consumer build"; }

step "consumer: run"
cd "$work"   # not the source or build tree
for exe in consumer_core consumer_sim_robot consumer_tool; do
  rc=0; out=$("$work/consumer/$exe") || rc=$?
  [ $rc -eq 0 ] || { echo "$out"; fail "$exe exited with $rc"; }
  echo "$out"
  grep -qx "$exe: OK" <<< "$out" || fail "$exe did not report OK"
done

step "installed tvcbf run (planar)"
out=$("$prefix/bin/tvcbf" run "$prefix/share/tvcbf/scenarios/circles_tvcbf.yaml" --out "$work/run_circles") \
  || { echo "$out"; fail "tvcbf run circles_tvcbf"; }
echo "$out"
grep -q "^circles_tvcbf (tvcbf, seed 1): safe" <<< "$out" || fail "circles_tvcbf: unexpected output"
for f in log.csv summary.json geometry.json scenario.yaml; do
  [ -s "$work/run_circles/$f" ] || fail "circles_tvcbf: no $f"
done

if [ "$mujoco" = 0 ]; then  # a TVCBF_WITH_MUJOCO=OFF build: plant: mujoco is a clear error
  step "installed tvcbf run (arm, plant: mujoco rejected without MuJoCo)"
  if err=$("$prefix/bin/tvcbf" run "$prefix/share/tvcbf/scenarios/fr3_board_top.yaml" --out "$work/run_board" \
             --set plant=mujoco 2>&1); then fail "plant: mujoco accepted without MuJoCo"; fi
  grep -q "plant mujoco needs a tvcbf built with MuJoCo" <<< "$err" || { echo "$err"; fail "no clear error for plant: mujoco"; }
  mujoco_plant=kinematic
else
  mujoco_plant=mujoco
fi
step "installed tvcbf run (arm on the $mujoco_plant plant; ../models/fr3/collision.yaml from share/tvcbf/scenarios)"
out=$("$prefix/bin/tvcbf" run "$prefix/share/tvcbf/scenarios/fr3_board_top.yaml" --out "$work/run_board" \
        --set duration=1.0 --set plant=$mujoco_plant) || { echo "$out"; fail "tvcbf run fr3_board_top"; }
echo "$out"
grep -q "^fr3_board_top (tvcbf, seed 1)" <<< "$out" || fail "fr3_board_top: unexpected output"
[ -s "$work/run_board/summary.json" ] || fail "fr3_board_top: no summary.json"
grep -qxE "plant: \"?$mujoco_plant\"?" "$work/run_board/scenario.yaml" || fail "fr3_board_top: not run on the $mujoco_plant plant"
"$python" - "$work/run_board/summary.json" <<'EOF' || fail "fr3_board_top: summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["ticks"] == 101, s["ticks"]
assert s["collided"] is False, s
EOF

step "Python package"
pkg=$prefix/$pythondir/tvcbf
if [ ! -d "$pkg" ]; then
  echo "not installed (no tvcbf_python target in this build): skipped"
elif [ "$sanitize" = 1 ]; then
  # An ASan-instrumented extension needs the ASan runtime preloaded into python.
  echo "sanitizer build: import skipped"
  [ -f "$pkg/__init__.py" ] || fail "no $pkg/__init__.py"
else
  [ -f "$pkg/__init__.py" ] || fail "no $pkg/__init__.py"
  PYTHONPATH="$prefix/$pythondir" "$python" - "$prefix" <<'EOF' || fail "import tvcbf from $prefix"
import glob, importlib, os, sys
prefix = os.path.realpath(sys.argv[1])
import tvcbf
where = os.path.realpath(tvcbf.__file__)
assert where.startswith(prefix + os.sep), f"tvcbf imported from {where}, not from {prefix}"
pkg = os.path.dirname(where)
exts = glob.glob(os.path.join(pkg, "*.so"))
assert exts, f"no extension module in {pkg}"
for ext in exts:
    mod = importlib.import_module("tvcbf." + os.path.basename(ext).split(".")[0])
    assert os.path.realpath(mod.__file__).startswith(prefix + os.sep), mod.__file__
# The bindings work from the prefix: a scaling query, and an installed arm
# scenario (its ../models robot file) loaded.
X_A = tvcbf.Pose.from_position_quaternion([-2, 0, 0], [1, 0, 0, 0])
X_B = tvcbf.Pose.from_position_quaternion([2, 0, 0], [1, 0, 0, 0])
r = tvcbf.compute_scaling(tvcbf.Shape.sphere(0.5), X_A, tvcbf.Shape.sphere(1.5), X_B)
assert r.status == "solved" and abs(r.alpha - 2.0) < 1e-9, (r.status, r.alpha)
tvcbf.load_scenario(os.path.join(prefix, "share", "tvcbf", "scenarios", "fr3_board_top.yaml"))
print("python: tvcbf", tvcbf.__version__, "from", pkg, "with", ", ".join(os.path.basename(e) for e in exts),
      "; alpha", r.alpha)
EOF
fi

echo "install_test: OK"
