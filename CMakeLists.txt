# ikeer: offline curation of robot-native co-speech motion datasets (IK-EER).
cmake_minimum_required(VERSION 3.22)
project(ikeer VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(IKEER_WERROR "Treat warnings as errors" ON)
option(IKEER_BUILD_TESTS "Build the test suite" ON)

# -- Third-party dependencies (all from Debian packages; tools/install-deps) --
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(octomap REQUIRED)
find_package(OpenMP REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(LibArchive REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
# The URDF's document order (urdfdom does not keep it) for the simulator body order of the
# tracking exports; urdfdom itself is built on it.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 for content, config and shard hashes

# Sanitizer / fuzz builds and the Eigen-vs-Ceres configuration check.
include(cmake/Hardening.cmake)

# One interface target carries the warning flags every first-party target uses.
add_library(ikeer_warnings INTERFACE)
target_compile_options(ikeer_warnings INTERFACE -Wall -Wextra -Wno-unknown-pragmas)
if(IKEER_WERROR)
  target_compile_options(ikeer_warnings INTERFACE -Werror)
endif()

# Third-party headers are included as system headers so their warnings do not
# hide ours.
add_library(ikeer_third_party INTERFACE)
target_link_libraries(ikeer_third_party INTERFACE
  Eigen3::Eigen Ceres::ceres OpenMP::OpenMP_CXX yaml-cpp nlohmann_json::nlohmann_json
  SQLite::SQLite3 LibArchive::LibArchive PkgConfig::SNDFILE PkgConfig::SAMPLERATE
  PkgConfig::TINYXML
  Threads::Threads OpenSSL::Crypto ${CMAKE_DL_LIBS})
target_include_directories(ikeer_third_party SYSTEM INTERFACE
  ${urdfdom_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
# TinyXML (urdfdom's own XML parser) for the URDF joint-graph check (retarget/urdf_joint_graph.h).
find_library(IKEER_TINYXML tinyxml REQUIRED)
target_link_libraries(ikeer_third_party INTERFACE ${urdfdom_LIBRARIES} ${OCTOMAP_LIBRARIES}
                      ${IKEER_TINYXML})
target_compile_definitions(ikeer_third_party INTERFACE IKEER_VERSION="${PROJECT_VERSION}")

# ikeer_add_module(NAME DIRS <dirs...> [EXCLUDE <dirs...>] [DEPS <targets...>]): a static
# library from every .cc under DIRS, minus the subfolders under EXCLUDE (which are modules of
# their own).
function(ikeer_add_module name)
  cmake_parse_arguments(M "" "" "DIRS;EXCLUDE;DEPS" ${ARGN})
  set(srcs)
  foreach(d ${M_DIRS})
    file(GLOB_RECURSE s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/*.cc)
    list(APPEND srcs ${s})
  endforeach()
  foreach(x ${M_EXCLUDE})
    list(FILTER srcs EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/${x}/")
  endforeach()
  if(NOT srcs)  # a module whose first sources have not landed yet
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ikeer_third_party ${M_DEPS})
    return()
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ikeer_third_party ${M_DEPS} PRIVATE ikeer_warnings)
  # Plug-ins are shared libraries that link against these symbols.
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# The modules, lowest first. Each DEPS names exactly the modules whose headers the module's own
# sources include, and only modules declared above it: dependencies point one way.
#   io                 readers and writers of the formats (motion, audio, npy/npz, tar, YAML)
#   retarget           kinematics, human model, IK, losses' maths, metrics
#   curation/core      the Stage API: Stage, Sequence record, declared parameters, registries,
#                      plug-ins
#   stages             the concrete stages (retarget/stages, filters, curation/stages); never
#                      seen by the engine except through the registry
#   curation           the engine: config, OpenJob, graph, runner, ledger, shards, reports
#   curation/builtins  where the built-in stages, losses and corpus formats are wired into the
#                      engine's registries (the one module that knows both engine and stages)
#   tools (the ikeer executable), tests: above all of them.
# tests/layers/layering_test.py reads these calls and fails on any include that does not follow
# them (and on a DEPS entry no source uses).
ikeer_add_module(ikeer_io DIRS io)
ikeer_add_module(ikeer_retarget DIRS retarget EXCLUDE retarget/stages DEPS ikeer_io)
ikeer_add_module(ikeer_curation_core DIRS curation/core DEPS ikeer_retarget ikeer_io)
ikeer_add_module(ikeer_stages DIRS retarget/stages filters curation/stages
                 DEPS ikeer_curation_core ikeer_retarget ikeer_io)
ikeer_add_module(ikeer_curation DIRS curation EXCLUDE curation/core curation/stages curation/builtins
                 DEPS ikeer_curation_core ikeer_retarget ikeer_io)
ikeer_add_module(ikeer_builtins DIRS curation/builtins
                 DEPS ikeer_curation ikeer_stages ikeer_curation_core)
# The browser viewer's markup, style and script (curation/view/viewer.*), compiled in as strings.
set(viewer_assets html css js)
foreach(kind ${viewer_assets})
  set(asset ${CMAKE_CURRENT_SOURCE_DIR}/curation/view/viewer.${kind})
  string(TOUPPER ${kind} KIND)
  file(READ ${asset} IKEER_VIEWER_${KIND})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${asset})
endforeach()
configure_file(curation/view/viewer_assets.cc.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
               @ONLY)
target_sources(ikeer_curation PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)

# ikeer_link_whole(TARGET): link every first-party archive whole into an executable, so a
# plug-in (dlopen'ed, resolving against the executable) may call any public function, not
# only those the executable happens to use; and export them (ENABLE_EXPORTS).
function(ikeer_link_whole target)
  set(archives)
  foreach(lib ikeer_builtins ikeer_curation ikeer_stages ikeer_curation_core ikeer_retarget ikeer_io)
    get_target_property(type ${lib} TYPE)
    if(type STREQUAL "STATIC_LIBRARY")
      list(APPEND archives $<TARGET_FILE:${lib}>)
    endif()
  endforeach()
  target_link_options(${target} PRIVATE -Wl,--whole-archive ${archives} -Wl,--no-whole-archive)
  set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
endfunction()

add_subdirectory(tools)

if(IKEER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
