#!/usr/bin/env bash
# The unit tests once more under AddressSanitizer and UndefinedBehaviorSanitizer
# (gcc, build-asan/): only the unit-test executables and the libraries they
# link are built (no apps, no benchmarks), at -O1 -g, and run by ctest (label
# "unit"); any report fails the run. Arguments go to ctest.
#
# Left out here (they run in the main suite, unsanitized): the few closed-loop
# unit tests that simulate tens of seconds of the arm, each minutes under the
# sanitizers, whose code paths the shorter tests below already cover:
#   ObserverClosedLoop.NoFalseAlarmInSixtySeconds...  60 s of arm per speed
#   ModelIdentification.RecoversTheArmsDynamics...    the calibration runs
#   ObserverClosedLoop.PaperCasesAreIsolated...       all paper cases end to end
#   ObserverClosedLoop.ShiftedBandCalibratesAndDetects a calibration and a run
#   SweepRun.MovingInObstacleIsHit...                 a sweep item end to end
#   ReactionClosedLoop.StopAndZeroGravity...          two reaction runs
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$repo/build-asan"
site="$("$repo/.venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
slow='^(ObserverClosedLoop\.NoFalseAlarmInSixtySeconds|ModelIdentification\.RecoversTheArmsDynamics|ObserverClosedLoop\.PaperCasesAreIsolated|ObserverClosedLoop\.ShiftedBandCalibratesAndDetects|SweepRun\.MovingInObstacleIsHit|ReactionClosedLoop\.StopAndZeroGravity)'
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DCDI_BUILD_BENCHMARKS=OFF -DCDI_STRICT_WARNINGS=OFF -DCMAKE_PREFIX_PATH="$site;$site/cmeel.prefix" -DCDI_VENV="$repo/.venv" \
  >/dev/null  # warnings: the main build enforces them (the sanitizers make gcc warn inside Simbody headers)
tests=(common_test model_test chain_dynamics_test faults_test messages_test observer_test plant_test
       simbody_chain_test reaction_test reference_test chain_reference_test sim_test sweep_test)
cmake --build "$build" -j "$(nproc)" --target "${tests[@]}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$build"
ctest -L unit -E "$slow" --output-on-failure -j "$(nproc)" --timeout 900 "$@"
