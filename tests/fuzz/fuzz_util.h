// Shared by the fuzz targets of tests/fuzz: the contract every target checks, and scratch files
// for the loaders that only read from paths.
//
// The contract: for any input bytes, a loader either succeeds or throws ikeer::Error (a clear,
// expected refusal). Anything else escaping — another exception type (yaml-cpp's, std::*), a
// crash, a sanitizer report, a hang (libFuzzer -timeout) or unbounded memory (-rss_limit_mb,
// -malloc_limit_mb) — is a finding. IKEER_FUZZ_EXPECT_ERROR wraps a target's body accordingly:
// an unexpected exception prints its type and message and aborts, so libFuzzer saves the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "io/error.h"

namespace ikeer::fuzz {

// A per-process scratch folder (removed at exit) for targets whose loaders read files.
const std::filesystem::path& ScratchDir();

// Writes `bytes` to ScratchDir()/name (replacing it) and returns the path.
std::filesystem::path WriteScratch(const std::string& name, std::string_view bytes);

// Splits `data` at lines that are exactly `marker` ("\n<marker>\n" separators): the parts in
// order. A target with several files in one input uses it (see the README of tests/fuzz).
std::vector<std::string_view> SplitSections(std::string_view data, std::string_view marker);

// The project's source folder (IKEER_SOURCE_DIR), for fixed inputs such as the G1 description.
std::filesystem::path SourceDir();

[[noreturn]] void Unexpected(const char* what);

}  // namespace ikeer::fuzz

#define IKEER_FUZZ_EXPECT_ERROR(body)                                            \
  do {                                                                           \
    try {                                                                        \
      body;                                                                      \
    } catch (const ::ikeer::Error&) {                                            \
      /* the expected refusal of bad input */                                    \
    } catch (const std::exception& e) {                                          \
      ::ikeer::fuzz::Unexpected(e.what());                                       \
    } catch (...) {                                                              \
      ::ikeer::fuzz::Unexpected("an exception not derived from std::exception"); \
    }                                                                            \
  } while (0)
