#include "common/run_fixture.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <mutex>
#include <sstream>

#include "io/tar_writer.h"

namespace ikeer::testing {
namespace fs = std::filesystem;

fs::path DemoCorpus(int sequences, double seconds, int seed) {
  static std::mutex mu;
  static std::map<std::string, fs::path> made;
  std::lock_guard<std::mutex> lock(mu);
  std::ostringstream key;
  key << sequences << "-" << seconds << "-" << seed;
  auto it = made.find(key.str());
  if (it != made.end()) return it->second;
  const fs::path dir = fs::temp_directory_path() /
                       ("ikeer-demo-corpus-" + std::to_string(::getpid()) + "-" + key.str());
  fs::remove_all(dir);
  std::ostringstream cmd;
  cmd << IkeerBinary() << " make-demo-corpus --out " << dir << " --sequences " << sequences
      << " --seconds " << seconds << " --seed " << seed;
  CommandResult r = RunCommand(cmd.str());
  if (r.exit_code != 0) {
    ADD_FAILURE() << "make-demo-corpus failed:\n" << r.output;
  }
  made[key.str()] = dir;
  // Removed at process exit.
  static struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      if (std::getenv("IKEER_KEEP_TEST_FILES") == nullptr) {
        for (auto& [k, p] : made) fs::remove_all(p, ec);
      }
    }
  } cleanup;
  return dir;
}

std::string DefaultTestStages(const std::string& drop_pattern, int delay_ms) {
  std::ostringstream s;
  s << "  - stage: load\n"
    << "  - stage: human_fk\n"
    << "  - stage: synthetic_retarget\n"
    << "    params: {delay_ms: " << delay_ms << "}\n"
    << "  - stage: drop_by_id\n"
    << "    params: {pattern: \"" << drop_pattern << "\"}\n";
  return s.str();
}

fs::path WriteTestJob(const fs::path& dir, const fs::path& corpus, const std::string& stages_yaml,
                      const std::string& extra_yaml) {
  std::ostringstream y;
  y << "name: e2e\n"
    << "corpus:\n  path: " << corpus.string() << "\n"
    << "robot: " << (SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() << "\n"
    << "plugins: [" << IKEER_TEST_STAGES_PLUGIN << "]\n"
    << "stages:\n"
    << stages_yaml << "output:\n  shard_max_mb: 0.25\n  shard_max_samples: 2\n"
    << "run:\n  progress: none\n"
    << extra_yaml;
  const fs::path path = dir / "job.yaml";
  WriteTextFile(path, y.str());
  return path;
}

CommandResult RunIkeer(const std::string& args, const std::string& env) {
  return RunCommand((env.empty() ? "" : env + " ") + IkeerBinary().string() + " " + args);
}

SampleSet ReadAllSamples(const fs::path& out) {
  SampleSet samples;
  const fs::path shards = out / "shards";
  if (!fs::exists(shards)) return samples;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(shards)) {
    if (e.path().extension() == ".tar" && e.path().filename().string()[0] != '.') {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    std::set<std::string> keys_here;
    for (auto& [name, bytes] : io::ReadTar(f.string())) {
      const size_t dot = name.find('.');
      const std::string key = name.substr(0, dot);
      const std::string ext = name.substr(dot + 1);
      if (!keys_here.count(key) && samples.count(key)) {
        ADD_FAILURE() << "sample " << key << " appears in more than one shard (" << f << ")";
      }
      keys_here.insert(key);
      samples[key][ext] = bytes;
    }
  }
  return samples;
}

::testing::AssertionResult SameSamples(const SampleSet& a, const SampleSet& b) {
  std::ostringstream why;
  int problems = 0;
  for (const auto& [key, members] : a) {
    auto it = b.find(key);
    if (it == b.end()) {
      why << "\n  " << key << ": only in the first set";
      ++problems;
      continue;
    }
    for (const auto& [ext, bytes] : members) {
      auto m = it->second.find(ext);
      if (m == it->second.end()) {
        why << "\n  " << key << "." << ext << ": only in the first set";
        ++problems;
      } else if (m->second != bytes) {
        why << "\n  " << key << "." << ext << ": bytes differ (" << bytes.size() << " vs "
            << m->second.size() << ")";
        ++problems;
      }
    }
    for (const auto& [ext, bytes] : it->second) {
      if (!members.count(ext)) {
        why << "\n  " << key << "." << ext << ": only in the second set";
        ++problems;
      }
    }
  }
  for (const auto& [key, members] : b) {
    if (!a.count(key)) {
      why << "\n  " << key << ": only in the second set";
      ++problems;
    }
  }
  if (problems == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << problems << " difference(s) between " << a.size()
                                       << " and " << b.size() << " samples:" << why.str();
}

std::vector<std::string> NonShardFiles(const fs::path& out) {
  std::vector<std::string> names;
  const fs::path shards = out / "shards";
  if (!fs::exists(shards)) return names;
  for (const auto& e : fs::directory_iterator(shards)) {
    const std::string n = e.path().filename().string();
    if (e.path().extension() != ".tar" || n[0] == '.') names.push_back(n);
  }
  return names;
}

std::vector<std::string> ReadLines(const fs::path& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

}  // namespace ikeer::testing
