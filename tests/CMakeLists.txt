find_package(doctest REQUIRED)
file(GLOB_RECURSE LSC_TEST_SOURCES CONFIGURE_DEPENDS unit/*.cpp)
add_executable(lsc_tests ${LSC_TEST_SOURCES})
# The tests read and write files with OpenImageIO itself, to check that the
# core's EXR/PNG files are what other tools see (the core does not link it).
target_link_libraries(lsc_tests PRIVATE lsc_all doctest::doctest OpenImageIO::OpenImageIO)
target_compile_definitions(lsc_tests PRIVATE
  LSC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LSC_SHARED_DIR="${LSC_SHARED_DIR}"
  LSC_PBRT_EXE="$<TARGET_FILE:lsc-pbrt>")
# One ctest entry per doctest test case, so the summary shows what ran.
list(APPEND CMAKE_MODULE_PATH ${doctest_DIR})
include(doctest)
doctest_discover_tests(lsc_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The LSC tested against the truth (lsc_truth/README.md): lsc_truth renders
# and caches per-light ground truth in the build tree, computes each scene's
# exact optimum on it, runs `lsc-pbrt --lsc` over seeds as a user would and
# judges every answer on the ground truth. One ctest entry per scene, then
# truth.summary for the overall coverage; label "truth" (ctest -L truth).
add_executable(lsc_truth lsc_truth/truth_main.cpp lsc_truth/truth_cli.cpp lsc_truth/truth_harness.cpp)
target_link_libraries(lsc_truth PRIVATE lsc_all)
target_compile_definitions(lsc_truth PRIVATE
  LSC_TRUTH_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/lsc_truth/scenes"
  LSC_PBRT_EXE="$<TARGET_FILE:lsc-pbrt>")
add_dependencies(lsc_truth lsc-pbrt)
add_dependencies(lsc_tests lsc_truth)  # scripts/test.sh builds lsc-pbrt and lsc_tests
set(LSC_TRUTH_SCENE_LIST twins hidden offscreen dimfill areagrid caustic)
# Overridable with -D (e.g. -DLSC_TRUTH_SEEDS=1-30 for a longer run).
# Ten seeds per scene for the default objective, three for the fewest-lights
# one (78 runs: about 20 CPU-min with the ground truth on a loaded CI
# machine, most of the CI's test time; bench_truth runs 30 of each).
if(NOT DEFINED LSC_TRUTH_SEEDS)
  set(LSC_TRUTH_SEEDS "1-10")
endif()
# Run configurations "name=flags|name=flags"; a configuration whose flags
# lsc-pbrt does not know (yet) is skipped with a message.
# Both objectives with the sample limit at 256 spp (the default 1024 lets a
# run take up to a minute): the answers must hold at any limit, a lower one
# only keeps more lights. "lights@1-3" runs that configuration on seeds 1-3
# only: it shares the decision statistic with the default objective and
# skips its pilots, so three runs per scene check what differs (the choice
# of the fewest lights) and keep the suite inside the CI budget. The default
# objective's verification adds no seeds to its first three of each scene
# (--lsc-verify-precision 10; default +-15 %): they narrow only the measured
# speed-up, while its verdict, which the suite judges, takes the first
# render of each scene alone. Its pilots add seeds only while the leading
# answer's interval is wider than a factor 2 (--lsc-pilot-precision 1;
# default +-25 %): they choose among confirmed answers, each of which must
# hold. With the variance's error taken over the seeds (equal_quality_time.h)
# the defaults' added seeds made twins, hidden and caustic at seeds 1-2 cost
# 100 -> 137 CPU s of renders; at precision 0.5, 122 (hidden still rendered
# 16-20 pilots a run, a clean-clone CI under load 6: truth.hidden 567 s).
if(NOT DEFINED LSC_TRUTH_CONFIGS)
  set(LSC_TRUTH_CONFIGS "default=--lsc-max-spp 256 --lsc-verify-precision 10 --lsc-pilot-precision 1|lights@1-3=--lsc-objective lights --lsc-max-spp 256")
endif()
# Scenes (and "summary") whose coverage failure is reported as skipped
# (exit 77) instead of failed. Empty: every scene's answers hold (issue 11).
if(NOT DEFINED LSC_TRUTH_KNOWN_FAILING)
  set(LSC_TRUTH_KNOWN_FAILING "")
endif()
string(REPLACE ";" "," _truth_known "${LSC_TRUTH_KNOWN_FAILING}")
set(_truth_args --work ${CMAKE_BINARY_DIR}/lsc_truth --seeds ${LSC_TRUTH_SEEDS}
  "--configs=${LSC_TRUTH_CONFIGS}" "--known-failing=${_truth_known},")
set(_truth_tests)
foreach(s ${LSC_TRUTH_SCENE_LIST})
  add_test(NAME truth.${s} COMMAND lsc_truth --scenes ${s} ${_truth_args})
  # A generous timeout: on a heavily shared machine a scene takes 5-10 min (2-3 CPU-min).
  set_tests_properties(truth.${s} PROPERTIES LABELS truth SKIP_RETURN_CODE 77 TIMEOUT 3000)
  list(APPEND _truth_tests truth.${s})
endforeach()
add_test(NAME truth.summary COMMAND lsc_truth --summary 1 ${_truth_args})
set_tests_properties(truth.summary PROPERTIES LABELS truth SKIP_RETURN_CODE 77 DEPENDS "${_truth_tests}")

# The farm workflow on a real single-node Slurm started by the test itself
# (tests/slurm/slurm_test.sh): skipped, with a message, where Slurm is not
# installed. RUN_SERIAL: it starts daemons and uses every core.
add_test(NAME "slurm: 4-task array of the demo scene, merge, LSC; a killed task requeued; a cancelled task resumed"
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_test.sh $<TARGET_FILE:lsc-pbrt> ${CMAKE_BINARY_DIR}/slurm-test)
set_tests_properties("slurm: 4-task array of the demo scene, merge, LSC; a killed task requeued; a cancelled task resumed" PROPERTIES
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 600)

# The harness's own tests (unit/lsc_truth_harness_test.cpp) link it into lsc_tests.
target_sources(lsc_tests PRIVATE lsc_truth/truth_harness.cpp)
target_include_directories(lsc_tests PRIVATE lsc_truth)
