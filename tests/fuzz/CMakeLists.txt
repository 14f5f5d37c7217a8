# Fuzz targets (one per tests/fuzz/<name>_fuzz.cc; see README.md here).
#
# Every build makes `ikeer_fuzz_<name>_replay`: the target with a plain main() that runs it once
# on each seed of corpus/<name>/ and each saved finding of regressions/<name>/ — a ctest
# (fuzz_<name>_replay), so every crash the fuzzers found stays fixed, with or without clang.
# With IKEER_FUZZ (clang; tools/fuzz and tools/test --sanitize configure it) each target is also
# linked with libFuzzer as `ikeer_fuzz_<name>`.
add_library(ikeer_fuzz_util STATIC fuzz_util.cc)
target_include_directories(ikeer_fuzz_util PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ikeer_fuzz_util PUBLIC ikeer_io PRIVATE ikeer_warnings)
target_compile_definitions(ikeer_fuzz_util PRIVATE IKEER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Each target links only the libraries its parser lives in (so the format targets build and
# link in seconds, without the solver stack); each library brings its own DEPS.
# tests/layers/layering_test.py checks these lists against the targets' includes.
set(libs_npy ikeer_io)
set(libs_npz ikeer_io)
set(libs_audio ikeer_io)
set(libs_keypoint_map ikeer_retarget ikeer_io)
set(libs_bvh ikeer_io)
set(libs_skeleton_map ikeer_retarget ikeer_io)
set(libs_robot ikeer_retarget ikeer_io)
set(libs_job_config ikeer_builtins)

file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(src ${fuzz_srcs})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${stem})
  if(NOT DEFINED libs_${name})  # a new target: give it its libraries above
    set(libs_${name} ikeer_builtins)
  endif()
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})

  # The target's objects, compiled once for both executables.
  add_library(ikeer_fuzz_${name}_objects OBJECT ${src} ${srcs_${name}})
  target_link_libraries(ikeer_fuzz_${name}_objects PRIVATE ikeer_fuzz_util ${libs_${name}}
                        ikeer_warnings)
  add_executable(ikeer_fuzz_${name}_replay replay_main.cc)
  target_link_libraries(ikeer_fuzz_${name}_replay PRIVATE ikeer_fuzz_${name}_objects
                        ikeer_fuzz_util ${libs_${name}} ikeer_warnings)
  set(inputs ${corpus})
  if(EXISTS ${regressions})
    list(APPEND inputs ${regressions})
  endif()
  add_test(NAME fuzz_${name}_replay COMMAND ikeer_fuzz_${name}_replay ${inputs})
  set_tests_properties(fuzz_${name}_replay PROPERTIES TIMEOUT 600)

  if(IKEER_FUZZ)
    add_executable(ikeer_fuzz_${name} $<TARGET_OBJECTS:ikeer_fuzz_${name}_objects>)
    target_link_libraries(ikeer_fuzz_${name} PRIVATE ikeer_fuzz_util ${libs_${name}}
                          ikeer_warnings)
    target_link_options(ikeer_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
