#!/usr/bin/env bash
# The unit tests once more under AddressSanitizer and UndefinedBehaviorSanitizer:
# only the unit-test executables and the libraries they link are built (no
# apps, no benchmarks), in the sanitized build that scripts/fuzz.sh shares
# (scripts/sanitized.sh: clang in build-san/; CDI_SAN_COMPILER=gcc: gcc in
# build-san-gcc/), and run by ctest (label "unit"); any report fails the run.
# Arguments go to ctest.
#
# Left out here (they run in the main suite, unsanitized): the few unit tests
# that simulate seconds to minutes of the arm or draw a distribution from many
# samples, each minutes under the sanitizers, whose code paths the shorter
# tests below already cover:
#   ObserverClosedLoop.NoFalseAlarmInSixtySeconds...  60 s of arm per speed
#   ModelIdentification.RecoversTheArmsDynamics...    the calibration runs
#   ObserverClosedLoop.PaperCasesAreIsolated...       all paper cases end to end
#   ObserverClosedLoop.ShiftedBandCalibratesAndDetects a calibration and a run
#   SweepRun.MovingInObstacleIsHit...                 a sweep item end to end
#   ReactionClosedLoop.StopAndZeroGravity...          two reaction runs
#   ReactionClosedLoop.ReflexLowersPeakForce...       reflex runs (reaction_test covers the controller)
#   CvodeReference.DiscreteObserversStayWithin...     every observer against CVODE over seconds of arm
#   CvodeReference.SimbodyPlantMatchesReference...    Simbody against CVODE over seconds of arm
#   MomentumGlr.UnderEncoderNoiseAloneTheStatistic... a statistic's distribution from many samples
#   MomentumGlr.StepOfExternalTorqueOnIrregularTimes. the estimate's bias over many irregular-time runs
#                                                     (minutes under the sanitizers; UnderEncoderNoiseAloneOn-
#                                                     IrregularTimes... runs the same windows sanitized)
#   RobotSweepRun.PandaStepAndBallAreFoundOnTheirLink a robot sweep item end to end (calibration and runs
#                                                     of the Panda; the robot tests below cover its parts)
#   SpatialIdentification.RecordingFitOfThePanda...   the Panda's identification from a closed-loop
#                                                     recording (CommandedMotionFitOfThePanda runs the same
#                                                     regressor and solver under the sanitizers)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[[ "${CDI_SAN_COMPILER:-clang}" == gcc ]] && build="$repo/build-san-gcc" || build="$repo/build-san"
slow='^(ObserverClosedLoop\.NoFalseAlarmInSixtySeconds|ModelIdentification\.RecoversTheArmsDynamics|ObserverClosedLoop\.PaperCasesAreIsolated|ObserverClosedLoop\.ShiftedBandCalibratesAndDetects|SweepRun\.MovingInObstacleIsHit|ReactionClosedLoop\.StopAndZeroGravity|ReactionClosedLoop\.ReflexLowersPeakForce|CvodeReference\.DiscreteObserversStayWithin|CvodeReference\.SimbodyPlantMatchesReference|MomentumGlr\.UnderEncoderNoiseAloneTheStatistic|MomentumGlr\.StepOfExternalTorqueOnIrregularTimes|RobotSweepRun\.PandaStepAndBallAreFoundOnTheirLink|SpatialIdentification\.RecordingFitOfThePanda)'
tests=(apps_test common_test model_test chain_dynamics_test faults_test messages_test observer_test plant_test
       simbody_chain_test reaction_test recording_test reference_test robot_reference_test sim_test sweep_test
       robot_sweep_test robot_detection_test spatial_identification_test)
"$repo/scripts/sanitized.sh" "${tests[@]}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$build"
# A unit-test executable missing from the list above is registered by ctest
# as <target>_NOT_BUILT, without the "unit" label: -L unit would skip its
# tests without a word. Every one of them is built here, or this fails.
not_built=$(ctest -N | sed -n 's/^ *Test *#[0-9]*: \(.*_NOT_BUILT\)$/\1/p')
if [[ -n "$not_built" ]]; then
  echo "asan: unit-test executables not built in $build (add them to tests=(...) in scripts/asan.sh):" >&2
  echo "$not_built" | sed 's/^/  /' >&2
  exit 1
fi
ctest -L unit -E "$slow" --no-tests=error --output-on-failure -j "$(nproc)" --timeout 900 "$@"
