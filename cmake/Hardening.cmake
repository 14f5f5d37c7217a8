# Sanitizer and fuzzing builds (tools/test --sanitize, tools/fuzz), and the check that every
# object linked into ikeer sees the same Eigen configuration as Debian's Ceres.
#
# Why the Eigen check exists: Debian's CeresConfig links the *static* libceres.a, whose objects
# carry their own weak copies of Eigen's inline functions (e.g. Eigen::internal::aligned_malloc
# in eigensparse.cc.o). The linker keeps one copy of each weak symbol — ours, since our objects
# come first — while libceres's inlined callers keep theirs. Eigen picks its allocator at compile
# time: EIGEN_MALLOC_ALREADY_ALIGNED is 1 (plain malloc/free) only for glibc, LP64, a 16-byte
# default alignment and no __SANITIZE_ADDRESS__; otherwise it is 0 (handmade_aligned_malloc:
# malloc + 16 bytes, original pointer stored in front). So a translation unit built with
# -fsanitize=address (or with -mavx / -march=native, which raises the alignment to 32) allocates
# with the handmade allocator and libceres frees the pointer with std::free: ASan's "attempting
# free on address which was not malloc()-ed" 16 bytes into the block, inside
# EigenSparseCholesky::Factorize. Fixed-size Eigen members would also change layout under a
# different EIGEN_MAX_STATIC_ALIGN_BYTES. Hence: the sanitizer build pins
# EIGEN_MALLOC_ALREADY_ALIGNED=1 (what libceres.a was compiled with; ASan's allocator returns
# 16-byte-aligned blocks on x86-64, which tests/io/eigen_config_test.cc checks), and every build
# refuses at configure time a flag set under which Eigen's configuration differs from Ceres's.

option(IKEER_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(IKEER_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
# Build type of the sanitizer build: optimised enough for the suite to run in minutes, with
# line tables for readable reports.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -DNDEBUG" CACHE STRING "C++ flags of the Sanitize build type")
set(CMAKE_C_FLAGS_SANITIZE "-O1 -DNDEBUG" CACHE STRING "C flags of the Sanitize build type")

if(IKEER_SANITIZE OR IKEER_FUZZ)
  # Every translation unit (first-party, tests, plug-ins) gets the same flags, so the run-time
  # checks see all of our code. Reports abort the process (-fno-sanitize-recover): a test with a
  # sanitizer report fails.
  set(_ikeer_san -fsanitize=address,undefined -fno-sanitize-recover=all)
  add_compile_options(${_ikeer_san} -fno-omit-frame-pointer)
  add_link_options(${_ikeer_san})
  # Same allocator choice as the uninstrumented libceres.a (see above).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-gline-tables-only)
    find_program(IKEER_LLD ld.lld)
    if(IKEER_LLD)  # links the ~50 instrumented executables several times faster than ld.bfd
      add_link_options(-fuse-ld=lld)
    endif()
  else()
    add_compile_options(-g1)
  endif()
endif()

if(IKEER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IKEER_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Coverage instrumentation for everything; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Eigen's configuration as our flags produce it must be the one Debian's libceres.a was compiled
# with (baseline x86-64: 16-byte alignment, malloc already aligned).
include(CheckCXXSourceCompiles)
get_directory_property(_ikeer_defs COMPILE_DEFINITIONS)
get_directory_property(_ikeer_opts COMPILE_OPTIONS)
set(CMAKE_REQUIRED_DEFINITIONS)
foreach(d ${_ikeer_defs})
  list(APPEND CMAKE_REQUIRED_DEFINITIONS -D${d})
endforeach()
string(REPLACE ";" " " CMAKE_REQUIRED_FLAGS "${_ikeer_opts}")
set(CMAKE_REQUIRED_LINK_OPTIONS ${_ikeer_san})
set(CMAKE_REQUIRED_INCLUDES ${EIGEN3_INCLUDE_DIR} ${EIGEN3_INCLUDE_DIRS})
check_cxx_source_compiles([=[
#include <Eigen/Core>
static_assert(EIGEN_MAX_ALIGN_BYTES == 16 && EIGEN_MAX_STATIC_ALIGN_BYTES == 16,
              "Eigen alignment differs from Debian's libceres (16 bytes)");
static_assert(EIGEN_MALLOC_ALREADY_ALIGNED == 1,
              "Eigen's allocator differs from Debian's libceres (plain malloc)");
int main() { return 0; }
]=] IKEER_EIGEN_MATCHES_CERES)
unset(CMAKE_REQUIRED_DEFINITIONS)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
unset(CMAKE_REQUIRED_INCLUDES)
if(NOT IKEER_EIGEN_MATCHES_CERES)
  message(FATAL_ERROR
    "These compiler flags give Eigen a different configuration (alignment or allocator) than "
    "Debian's libceres.a was built with; objects of both are linked together and would mix "
    "Eigen allocators (frees of pointers the other side allocated). Do not add -mavx / "
    "-march=native / EIGEN_MAX_ALIGN_BYTES, or rebuild Ceres with the same flags. "
    "See cmake/Hardening.cmake and CMakeFiles/CMakeError.log.")
endif()
