# One GoogleTest executable per module folder (tests/<module>/*_test.cc); ctest sees every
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

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*_test.cc)
  if(NOT srcs)
    continue()
  endif()
  file(GLOB helpers CONFIGURE_DEPENDS ${dir}/*_testlib.cc ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc)
  set(target ikeer_${module}_tests)
  add_executable(${target} ${srcs} ${helpers})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ikeer_filters ikeer_curation ikeer_retarget ikeer_io
                        GTest::gtest GTest::gmock GTest::gtest_main ${orocos_kdl_LIBRARIES}
                        ikeer_warnings)
  target_include_directories(${target} SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(${target} PRIVATE
    IKEER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IKEER_SHARED_DIR="${IKEER_SHARED_DIR}"
    IKEER_PYTHON="${IKEER_PYTHON}"
    IKEER_BINARY="$<TARGET_FILE:ikeer>")
  add_dependencies(${target} ikeer)
  gtest_discover_tests(${target} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()
