// Items processed in parallel, committed in order: the runner's execution scheme (runner.h).
// n items run on `threads` OpenMP workers; each result waits in a reorder buffer until every
// item before it is committed, so what the commit step writes (shards, ledger, reports) is
// byte-identical whatever the thread count. At most `window` items are fetched ahead of the
// commit point, which bounds the memory held by finished-but-waiting results.
//
//   const size_t committed = OrderedParallel<Result>(
//       n, threads, window,
//       [&] { return [stages = MakeStages()](size_t i) mutable { return Process(stages, i); }; },
//       [&](Result& r) { Write(r); return true; });  // false: stop fetching (a simulated kill)
//
// Each worker makes its own state once through make_worker() (e.g. its stage instances; they
// are per thread by contract) and calls it for every item it takes. The first exception — from
// make_worker, a worker or commit — stops the fetching; it is rethrown once the workers end.
#pragma once

#include <omp.h>

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <utility>

namespace ikeer::curation {

// Returns how many items were committed (n unless commit returned false or something threw).
template <typename Result, typename MakeWorker, typename Commit>
size_t OrderedParallel(size_t n, int threads, size_t window, MakeWorker make_worker,
                       Commit commit) {
  std::mutex mu;
  std::condition_variable cv;
  size_t next_fetch = 0, next_commit = 0;
  std::map<size_t, Result> ready;
  std::exception_ptr error;
  bool stop = false;
  const auto fail = [&](std::exception_ptr e) {  // under mu
    if (!error) error = e;
    stop = true;
    cv.notify_all();
  };

#pragma omp parallel num_threads(threads)
  {
    std::optional<decltype(make_worker())> worker;
    try {
      worker.emplace(make_worker());
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      fail(std::current_exception());
    }
    while (worker) {
      size_t i;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return stop || next_fetch >= n || next_fetch < next_commit + window; });
        if (stop || next_fetch >= n) break;
        i = next_fetch++;
      }
      Result r;
      try {
        r = (*worker)(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        fail(std::current_exception());
        break;
      }
      std::lock_guard<std::mutex> lock(mu);
      ready.emplace(i, std::move(r));
      try {
        while (!stop && !ready.empty() && ready.begin()->first == next_commit) {
          auto node = ready.extract(ready.begin());
          const bool go_on = commit(node.mapped());
          ++next_commit;
          if (!go_on) stop = true;
        }
      } catch (...) {
        fail(std::current_exception());
      }
      cv.notify_all();
    }
  }
  if (error) std::rethrow_exception(error);
  return next_commit;
}

}  // namespace ikeer::curation
