// Runs a piece of code in a forked child under a memory cap and a watchdog, for the input-limit
// tests: a parser handed a file that claims a huge size must refuse it (or read only what is
// really there) quickly and with bounded memory, and must not die of std::bad_alloc.
//
// The cap is RLIMIT_AS (address space) = the process's current size + `extra_bytes`, so an
// allocation the claim would cause fails at once instead of being overcommitted and never
// touched. Under AddressSanitizer (which reserves terabytes of shadow address space) the cap
// cannot be applied; the child's peak resident memory is still measured and the watchdog still
// runs, so the tests keep their meaning except for never-touched allocations.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace ikeer::testing {

struct CappedResult {
  enum Outcome { kReturned, kError, kOtherException, kKilled } outcome = kKilled;
  std::string message;     // what the code returned, or the exception's message
  int signal = 0;          // kKilled: the signal (SIGALRM = the watchdog fired)
  int64_t rss_growth = 0;  // peak resident bytes of the child above its size at the start
  bool cap_applied = false;
};

// `body` returns a short description of its result (e.g. "256 samples"). ikeer::Error thrown by
// it is kError, any other exception kOtherException (std::bad_alloc included).
CappedResult RunUnderMemoryCap(const std::function<std::string()>& body, int64_t extra_bytes,
                               int timeout_s);

// For gtest messages.
std::string Describe(const CappedResult& r);

}  // namespace ikeer::testing
