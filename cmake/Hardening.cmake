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
# Build type of the sanitizer build: -O1, so that Eigen's expression templates are inlined (at
# -O0 every coefficient access is a call, and the demo job ran ~380x slower than the Release
# build: 354 s against 0.93 s for 3 sequences of 6 s), with line tables for readable reports.
# NDEBUG stays undefined: Eigen's own index and size assertions are a check ASan cannot make
# inside a fixed-size matrix. CMake has already put an empty CMAKE_<LANG>_FLAGS_SANITIZE into
# the cache when project() ran with this custom build type, so a plain set(... CACHE) would
# never take effect (until 2026-12-18 it did not, and the sanitizer build was -O0): an empty
# value is replaced here, one given with -D is kept.
foreach(lang C CXX)
  if(NOT CMAKE_${lang}_FLAGS_SANITIZE)
    set(CMAKE_${lang}_FLAGS_SANITIZE "-O1" CACHE STRING "${lang} flags of the Sanitize build type"
        FORCE)
  endif()
endforeach()

if(IKEER_SANITIZE OR IKEER_FUZZ)
  # Every translation unit (first-party, tests, plug-ins) gets the same flags, so the run-time
  # checks see all of our code. Reports abort the process (-fno-sanitize-recover): a test with a
  # sanitizer report fails.
  set(_ikeer_san -fsanitize=address,undefined -fno-sanitize-recover=all)
  add_compile_options(${_ikeer_san} -fno-omit-frame-pointer)
  add_link_options(${_ikeer_san})
  # The test executables' own code (GoogleTest cases, tests/common; target property
  # IKEER_TEST_CODE, tests/CMakeLists.txt) at -O0: the checks are the same at any optimisation
  # level, the time of the suite goes into the libraries' code they call (the pipeline, solvers,
  # parsers: -O1 above), and -O0 takes ~40 % off those ~100 files' compile time.
  add_compile_options($<$<BOOL:$<TARGET_PROPERTY:IKEER_TEST_CODE>>:-O0>)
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
  # Coverage instrumentation for the code the fuzz targets reach (libraries, ikeer, the
  # targets); only the fuzz targets link libFuzzer's main. Not for test executables (target
  # property IKEER_TEST_CODE, tests/CMakeLists.txt), which no fuzzer runs.
  add_compile_options($<$<NOT:$<BOOL:$<TARGET_PROPERTY:IKEER_TEST_CODE>>>:-fsanitize=fuzzer-no-link>)
endif()

# Eigen's configuration as our flags produce it must be the one Debian's libceres.a was compiled
# with (baseline x86-64: 16-byte alignment, malloc already aligned).
include(CheckCXXSourceCompiles)
get_directory_property(_ikeer_defs COMPILE_DEFINITIONS)
get_directory_property(_ikeer_opts COMPILE_OPTIONS)
list(FILTER _ikeer_opts EXCLUDE REGEX "^\\$<")  # per-target options (coverage, -O0 of tests)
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
