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

# ikeer_test_folder(<folder> [library]) / ikeer_test_uses(<folder>/<name>_test <libraries...>):
# the declarations below, kept as variables for the loop that makes the executables.
macro(ikeer_test_folder folder)
  set(ikeer_test_folder_${folder} ${ARGN})
  set(ikeer_test_folder_${folder}_declared ON)
endmacro()
macro(ikeer_test_uses test)
  string(REPLACE "/" "_" _key ${test})
  set(ikeer_test_uses_${_key} ${ARGN})
endmacro()

# The shared test code (tests/common), one library per module it needs, so that a test links no
# more than it uses: ikeer_test_library(NAME SOURCES <files...> DEPS <libraries...>). Headers of
# tests/common without a .cc of their own (g1_fixture.h, fd_jacobian.h, ...) belong to no library;
# the layering check follows them into the tests that include them.
function(ikeer_test_library name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  list(TRANSFORM L_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  add_library(${name} STATIC ${L_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${L_DEPS} GTest::gtest GTest::gmock PRIVATE ikeer_warnings)
  # Test code (not the libraries under test): the sanitizer build compiles it at -O0 and without
  # fuzzer coverage (cmake/Hardening.cmake).
  set_target_properties(${name} PROPERTIES IKEER_TEST_CODE ON)
endfunction()
# Scratch folders, paths, running Python and the ikeer binary, memory caps, run fixtures.
ikeer_test_library(ikeer_test_common
  SOURCES common/test_util.cc common/memory_cap.cc common/run_fixture.cc DEPS ikeer_io)
target_compile_definitions(ikeer_test_common PRIVATE
  IKEER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IKEER_SHARED_DIR="${IKEER_SHARED_DIR}"
  IKEER_PYTHON="${IKEER_PYTHON}"
  IKEER_BINARY="$<TARGET_FILE:ikeer>")
# One stage on a Sequence record, through the built-in registries.
ikeer_test_library(ikeer_test_stage_harness
  SOURCES common/stage_harness.cc DEPS ikeer_test_common ikeer_builtins)

# What a test links (tests/<folder>/<name>_test.cc): ikeer_test_common, its folder's module
# (ikeer_test_folder(<folder> <library>)) and whatever ikeer_test_uses(<folder>/<name>_test
# <libraries...>) declares for it -- a module above its folder's, or a tests/common library. Each
# library brings its own DEPS and nothing else is linked; tests/layers/layering_test.py fails on a
# test that includes a module it does not link, naming the file and the include.
ikeer_test_folder(io ikeer_io)
ikeer_test_folder(retarget ikeer_retarget)
ikeer_test_folder(filters ikeer_stages)
ikeer_test_folder(curation ikeer_curation)
ikeer_test_folder(view ikeer_curation)
ikeer_test_folder(tools)  # they run the `ikeer` executable; what else they use is declared
ikeer_test_uses(io/amass_motion_test ikeer_retarget)
ikeer_test_uses(io/motion_resampling_test ikeer_retarget)
ikeer_test_uses(io/yaml_repeated_keys_test ikeer_builtins)
ikeer_test_uses(retarget/frame_blocks_test ikeer_stages)
ikeer_test_uses(retarget/losses_test ikeer_stages)
ikeer_test_uses(retarget/loss_refinement_test ikeer_stages)
ikeer_test_uses(retarget/ik_init_stage_test ikeer_builtins)
ikeer_test_uses(retarget/ikeer_refine_test ikeer_test_stage_harness)
ikeer_test_uses(retarget/retarget_metrics_stage_test ikeer_test_stage_harness)
ikeer_test_uses(filters/ground_scene_test ikeer_test_stage_harness)
ikeer_test_uses(filters/human_plausibility_test ikeer_builtins)
ikeer_test_uses(filters/robot_attributes_test ikeer_test_stage_harness)
ikeer_test_uses(filters/robot_checks_test ikeer_test_stage_harness)
ikeer_test_uses(curation/corpora_test ikeer_test_stage_harness)
ikeer_test_uses(curation/eval_test ikeer_test_stage_harness)
ikeer_test_uses(curation/products_test ikeer_test_stage_harness)
ikeer_test_uses(curation/set_overrides_test ikeer_builtins)
ikeer_test_uses(curation/yaml_limits_test ikeer_builtins)
ikeer_test_uses(tools/demo_corpus_test ikeer_retarget)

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

# One executable per test file (tests/<folder>/<name>_test.cc -> ikeer_<folder>_<name>_test),
# so one broken file never blocks the others and ctest runs them in parallel.
file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${test_srcs})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  if(NOT ikeer_test_folder_${module}_declared)
    message(FATAL_ERROR "${src}: declare what tests/${module}/ links: ikeer_test_folder(${module} ...)")
  endif()
  set(target ikeer_${module}_${name})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE ${ikeer_test_folder_${module}}
                        ${ikeer_test_uses_${module}_${name}} ikeer_test_common GTest::gtest_main
                        ${orocos_kdl_LIBRARIES} ikeer_warnings)
  target_include_directories(${target} SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  set_target_properties(${target} PROPERTIES IKEER_TEST_CODE ON)
  # No test dlopens a plug-in itself (the plug-ins are loaded by the `ikeer` executable the test
  # runs), so none is linked whole (ikeer_link_whole): a test links what it uses. Those that run
  # the executable or name a plug-in need them built first.
  file(READ ${src} text)
  if(text MATCHES "RunIkeer|IkeerBinary|IKEER_[A-Z_]*PLUGIN")
    add_dependencies(${target} ikeer ikeer_test_stages_plugin ikeer_test_no_entry_plugin
                     ikeer_example_loss_plugin)
  endif()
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

# The layering check: every first-party #include follows the module graph declared above and in
# ../CMakeLists.txt (ikeer_add_module's DEPS), read from those files.
add_test(NAME layering
         COMMAND ${IKEER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layers/layering_test.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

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
