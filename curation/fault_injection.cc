#include "curation/fault_injection.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>

namespace ikeer::curation {
namespace {

struct FaultSpec {
  std::string point;
  long count = 0;
};

const FaultSpec& Spec() {
  static const FaultSpec spec = [] {
    FaultSpec s;
    const char* env = std::getenv("IKEER_FAULT");
    if (env == nullptr) return s;
    const char* colon = std::strchr(env, ':');
    if (colon == nullptr) return s;
    s.point.assign(env, colon - env);
    s.count = std::strtol(colon + 1, nullptr, 10);
    return s;
  }();
  return spec;
}

std::atomic<long> hits{0};

}  // namespace

void FaultPoint(const char* point) {
  const FaultSpec& spec = Spec();
  if (spec.count <= 0 || spec.point != point) return;
  if (++hits == spec.count) ::kill(::getpid(), SIGKILL);
}

}  // namespace ikeer::curation
