#include "fuzz_util.h"

#include <unistd.h>

#include <fstream>
#include <typeinfo>

namespace ikeer::fuzz {

const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() /
                              ("ikeer-fuzz-" + std::to_string(static_cast<long>(getpid())));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

std::filesystem::path WriteScratch(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = ScratchDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) Unexpected(("cannot write scratch file " + p.string()).c_str());
  return p;
}

std::vector<std::string_view> SplitSections(std::string_view data, std::string_view marker) {
  std::vector<std::string_view> parts;
  const std::string sep = "\n" + std::string(marker) + "\n";
  size_t start = 0;
  for (;;) {
    const size_t at = data.find(sep, start);
    if (at == std::string_view::npos) break;
    parts.push_back(data.substr(start, at - start + 1));  // keep the part's final newline
    start = at + sep.size();
  }
  parts.push_back(data.substr(start));
  return parts;
}

std::filesystem::path SourceDir() { return IKEER_SOURCE_DIR; }

void Unexpected(const char* what) {
  std::fprintf(stderr, "ikeer fuzz: unexpected failure (not an ikeer::Error): %s\n", what);
  std::abort();
}

}  // namespace ikeer::fuzz
