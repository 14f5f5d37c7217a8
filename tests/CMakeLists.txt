# GoogleTest executables (one per tests/<module>/<name>_test.cc file); ctest sees every
# TEST individually through gtest_discover_tests.
find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)  # test-only oracle for forward kinematics
include(GoogleTest)

# Where the tests find the project's files, the shared reference data (optional) and the
# Python interpreter that has numpy (Debian's, not a pyenv shim).
get_filename_component(IKEER_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
find_program(IKEER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT IKEER_PYTHON)
  find_program(IKEER_PYTHON NAMES python3)
endif()

# One executable per test file (tests/<module>/<name>_test.cc -> ikeer_<module>_<name>_test),
# so one broken file never blocks the others and ctest runs them in parallel.
file(GLOB common_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc)
add_library(ikeer_test_common STATIC ${common_srcs})
target_include_directories(ikeer_test_common PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ikeer_test_common PUBLIC ikeer_curation ikeer_stages ikeer_curation_core ikeer_retarget ikeer_io
                      GTest::gtest GTest::gmock PRIVATE ikeer_warnings)
# Test code (not the libraries under test): the sanitizer build compiles it at -O0 and without
# fuzzer coverage (cmake/Hardening.cmake).
set_target_properties(ikeer_test_common PROPERTIES IKEER_TEST_CODE ON)
target_compile_definitions(ikeer_test_common PRIVATE
  IKEER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IKEER_SHARED_DIR="${IKEER_SHARED_DIR}"
  IKEER_PYTHON="${IKEER_PYTHON}"
  IKEER_BINARY="$<TARGET_FILE:ikeer>")

# Plug-ins the engine tests load (built like a user's plug-in: a MODULE against ikeer's headers,
# resolving ikeer's symbols from the executable that loads it).
add_library(ikeer_test_stages_plugin MODULE plugins/test_stages_plugin.cc)
target_include_directories(ikeer_test_stages_plugin PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ikeer_test_stages_plugin PRIVATE Eigen3::Eigen yaml-cpp ikeer_warnings)
add_library(ikeer_test_no_entry_plugin MODULE plugins/no_entry_plugin.cc)
add_library(ikeer_example_loss_plugin MODULE plugins/example_loss_plugin.cc)
target_include_directories(ikeer_example_loss_plugin PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ikeer_example_loss_plugin PRIVATE Eigen3::Eigen Ceres::ceres yaml-cpp
                      ikeer_warnings)
target_compile_definitions(ikeer_test_common PUBLIC
  IKEER_TEST_STAGES_PLUGIN="$<TARGET_FILE:ikeer_test_stages_plugin>"
  IKEER_TEST_NO_ENTRY_PLUGIN="$<TARGET_FILE:ikeer_test_no_entry_plugin>"
  IKEER_EXAMPLE_LOSS_PLUGIN="$<TARGET_FILE:ikeer_example_loss_plugin>")

file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${test_srcs})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  set(target ikeer_${module}_${name})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE ikeer_test_common GTest::gtest_main
                        ${orocos_kdl_LIBRARIES} ikeer_warnings)
  target_include_directories(${target} SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  ikeer_link_whole(${target})
  set_target_properties(${target} PROPERTIES IKEER_TEST_CODE ON)
  add_dependencies(${target} ikeer ikeer_test_stages_plugin ikeer_test_no_entry_plugin
                   ikeer_example_loss_plugin)
  gtest_discover_tests(${target} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  list(APPEND gtest_targets ${target})
endforeach()

# The sanitizer pass's skip list: tests labelled `sanitize_skip`, which `tools/test --sanitize`
# leaves out (ctest -LE sanitize_skip) so that it fits in CI beside the normal suite; the normal
# suite runs all of them, `tools/test --sanitize --all` runs them under the sanitizers too. What
# is skipped repeats pipeline runs other kept tests make under the sanitizers (demo_job below
# runs the full method on every defect kind; RunE2E, Trim, ResourceFaults, ... keep one case
# each) and is slow under ASan (times in README.md, Reliability). gtest cases are matched by
# regular expressions on their ctest names (`[.]` for a dot; they are discovered at build time, so the label is
# set by a ctest include file that runs after the discovered tests'); other tests are labelled
# where they are declared.
set(IKEER_SANITIZE_SKIP
  # Large pipeline runs, whose stages demo_job runs under the sanitizers on every defect kind:
  # the CMU clips through three robots, the filters' acceptance corpus, every shipped robot's
  # job, the bench, `ikeer workspace`, the robot filter on demo sequences, the human filter per
  # corpus seed.
  "^CmuPipelineTest[.]" "^FilterAcceptance[.]" "^RobotsTest[.]" "^BenchTest[.]"
  "^WorkspaceTest[.]" "^RobotAttributesTest[.]" "^Seeds/DemoCorpusTest[.]"
  # Repeats for determinism and resume (the same run again with other threads, shards, seeds or
  # kill points); one of each family stays: KillAndResume at kept_committed_1, DamagedLedger
  # truncated_half, and RunE2E / Trim / ResourceFaults' resumes.
  "SameBytes" "ResumeAndThreadCount" "ShardedTasksMerge" "^DemoCorpusTest[.](Same|Different)Seed"
  "^AtEveryCommitStep/KillAndResume[.].*/(kept_committed_2|sample_added|shard_renamed|rejected)"
  "^Damage/DamagedLedger[.].*(truncated_empty|deleted|overwritten)"
  # Sampling-heavy property checks (millions of FK samples, brute-force oracles): reachability
  # maps per shipped end effector and rebuilt for the cache checks, capsule distances.
  "^G1/DefaultsTest[.]" "^SegmentDistanceTest[.]MatchesBruteForceSampling$"
  "^ReachabilityMapTest[.](CacheRoundTrip|SameOptionsSameBytes|CorruptCache|NoCacheDirOrHash)"
)
string(JOIN "|" skip_regex ${IKEER_SANITIZE_SKIP})
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/sanitize_skip_labels.cmake CONTENT [=[
# Generated by tests/CMakeLists.txt: the label sanitize_skip on the discovered gtest cases that
# the sanitizer pass skips.
foreach(target @gtest_targets@)
  foreach(test IN LISTS ${target}_TESTS)
    if(test MATCHES "@skip_regex@")
      set_tests_properties("${test}" PROPERTIES LABELS sanitize_skip)
    endif()
  endforeach()
endforeach()
]=] @ONLY)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_BINARY_DIR}/sanitize_skip_labels.cmake)

# Fuzz targets and the replay of their corpora and regression inputs (tests/fuzz/README.md).
add_subdirectory(fuzz)

# Style: every first-party C++ file is clang-formatted (.clang-format, Google base).
find_program(IKEER_CLANG_FORMAT clang-format)
if(IKEER_CLANG_FORMAT)
  add_test(NAME clang_format COMMAND ${PROJECT_SOURCE_DIR}/tools/check-format
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # Not a test of the build: the sanitizer pass need not repeat it.
  set_tests_properties(clang_format PROPERTIES LABELS sanitize_skip)
endif()

# `ikeer submit` on a real one-node Slurm cluster started on localhost (tests/slurm): needs root
# to install slurm-wlm/munge and start the daemons; skipped (exit 77) otherwise.
add_test(NAME slurm_cluster
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_cluster_test.sh
                 $<TARGET_FILE:ikeer> ${PROJECT_SOURCE_DIR} ${IKEER_PYTHON})
# The sanitizer pass skips it: it installs and starts Slurm daemons, and the `ikeer submit`
# it drives is tested under the sanitizers by SlurmSubmitCli / SlurmScripts.
set_tests_properties(slurm_cluster PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
                     LABELS sanitize_skip)

# The end-to-end demo job (tests/tools/demo_job_test.py): tools/demo's steps on a 10-sequence
# corpus with every defect kind. The sanitizer pass's pipeline run.
add_test(NAME demo_job
         COMMAND ${IKEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/demo_job_test.py
                 $<TARGET_FILE:ikeer> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/demo_job)
set_tests_properties(demo_job PROPERTIES TIMEOUT 900 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

# The trainer's side (tests/python, package python/ikeer_data): one fixture run of the shipped
# demo job on a short demo corpus, shared by the Python tests (ctest fixture), with Debian's
# python3-numpy and python3-torch. Each test script exits non-zero on failure.
set(IKEER_PY_FIXTURE ${CMAKE_CURRENT_BINARY_DIR}/python_fixture)
add_test(NAME python_fixture
         COMMAND ${IKEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/make_fixture.py
                 $<TARGET_FILE:ikeer> ${PROJECT_SOURCE_DIR} ${IKEER_PY_FIXTURE})
set_tests_properties(python_fixture PROPERTIES FIXTURES_SETUP ikeer_python_run TIMEOUT 600)
add_test(NAME python_windows_test
         COMMAND ${IKEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/windows_test.py)
set_tests_properties(python_windows_test PROPERTIES TIMEOUT 300
                     ENVIRONMENT "OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
foreach(script shard_dataset_test train_smoke_test)
  add_test(NAME python_${script}
           COMMAND ${IKEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/${script}.py
                   ${IKEER_PY_FIXTURE})
  set_tests_properties(python_${script} PROPERTIES FIXTURES_REQUIRED ikeer_python_run
                       TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
endforeach()
# The sanitizer pass skips the Python side: its code is not instrumented, and its fixture (the
# demo job on 9 sequences of 12 s) repeats demo_job's run on a larger corpus.
set_tests_properties(python_fixture python_windows_test python_shard_dataset_test
                     python_train_smoke_test PROPERTIES LABELS sanitize_skip)

# `ikeer view` / `ikeer render` in a real browser (tests/view/viewer_browser_test.py, Debian's
# headless Chromium over the DevTools pipe; ffprobe for the video). One fixture run, then the
# page's checks, a 100-sample page and the mp4.
set(viewer_work ${CMAKE_CURRENT_BINARY_DIR}/viewer_work)
foreach(step setup browser load100 render)
  add_test(NAME viewer_${step}
           COMMAND ${IKEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer_browser_test.py ${step}
                   --ikeer $<TARGET_FILE:ikeer> --source ${PROJECT_SOURCE_DIR}
                   --shared ${IKEER_SHARED_DIR} --work ${viewer_work})
  set_tests_properties(viewer_${step} PROPERTIES TIMEOUT 900)
endforeach()
set_tests_properties(viewer_setup PROPERTIES FIXTURES_SETUP viewer_run)
set_tests_properties(viewer_browser viewer_render PROPERTIES FIXTURES_REQUIRED viewer_run)
# The sanitizer pass skips the browser checks (the page's script runs in Chromium, not ours;
# demo_job writes the viewer page under the sanitizers), whose steps run the demo job on 4, 100
# and one 60 s sequence(s).
set_tests_properties(viewer_setup viewer_browser viewer_load100 viewer_render
                     PROPERTIES LABELS sanitize_skip)
