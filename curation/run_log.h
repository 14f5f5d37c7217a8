// The run log: timestamped lines in OUT/logs/task-NNN.log, appended across resumes (start and
// end of each invocation, every drop and failure, every trim cut). Thread-safe.
#pragma once

#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>

namespace ikeer::curation {

class RunLog {
 public:
  explicit RunLog(const std::filesystem::path& path);
  // One line, prefixed with the UTC time (ISO 8601), flushed at once (a killed run keeps it).
  void Line(const std::string& text);

 private:
  std::mutex mu_;
  std::ofstream out_;
};

}  // namespace ikeer::curation
