#include "curation/view/stl_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "io/error.h"

namespace ikeer::curation::view {
namespace {

// Welds equal corners: maps each distinct (x, y, z) bit pattern to one vertex index.
class Welder {
 public:
  uint32_t Add(float x, float y, float z) {
    const std::array<float, 3> key = {x + 0.0f, y + 0.0f, z + 0.0f};  // -0 == +0
    auto [it, inserted] = index_.try_emplace(key, static_cast<uint32_t>(index_.size()));
    if (inserted) mesh_.positions.insert(mesh_.positions.end(), key.begin(), key.end());
    return it->second;
  }
  void Triangle(uint32_t a, uint32_t b, uint32_t c) {
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }
  TriangleMesh Take() { return std::move(mesh_); }

 private:
  std::map<std::array<float, 3>, uint32_t> index_;
  TriangleMesh mesh_;
};

float ReadFloat(const char* p) {
  float f;
  std::memcpy(&f, p, 4);  // STL is little-endian, as every platform ikeer builds on
  return f;
}

TriangleMesh ParseBinary(std::string_view bytes, uint32_t n, const std::string& source) {
  Welder w;
  for (uint32_t t = 0; t < n; ++t) {
    const char* rec = bytes.data() + 84 + 50 * static_cast<size_t>(t);
    uint32_t v[3];
    for (int c = 0; c < 3; ++c) {
      const float x = ReadFloat(rec + 12 + 12 * c);
      const float y = ReadFloat(rec + 16 + 12 * c);
      const float z = ReadFloat(rec + 20 + 12 * c);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        throw Error(source + ": triangle " + std::to_string(t) + " has a non-finite vertex");
      }
      v[c] = w.Add(x, y, z);
    }
    w.Triangle(v[0], v[1], v[2]);
  }
  return w.Take();
}

TriangleMesh ParseAscii(std::string_view bytes, const std::string& source) {
  std::istringstream in{std::string(bytes)};
  std::string token;
  in >> token;
  if (token != "solid") {
    throw Error(source +
                ": neither a binary STL (size is not 84 + 50 x the triangle count) nor "
                "an ASCII STL (does not start with \"solid\")");
  }
  std::getline(in, token);  // the solid's name
  Welder w;
  std::vector<uint32_t> corners;
  int64_t facet = 0;
  while (in >> token) {
    if (token == "vertex") {
      float x, y, z;
      if (!(in >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        throw Error(source + ": facet " + std::to_string(facet) + ": malformed vertex");
      }
      corners.push_back(w.Add(x, y, z));
    } else if (token == "endfacet") {
      if (corners.size() != 3) {
        throw Error(source + ": facet " + std::to_string(facet) + " has " +
                    std::to_string(corners.size()) + " vertices, expected 3");
      }
      w.Triangle(corners[0], corners[1], corners[2]);
      corners.clear();
      ++facet;
    } else if (token == "endsolid") {
      break;
    } else if (token != "facet" && token != "normal" && token != "outer" && token != "loop" &&
               token != "endloop") {
      // The three numbers of "facet normal nx ny nz" are skipped here too.
      char* end = nullptr;
      std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0') {
        throw Error(source + ": facet " + std::to_string(facet) + ": unexpected token \"" + token +
                    "\"");
      }
    }
  }
  if (!corners.empty()) throw Error(source + ": the last facet is not closed (truncated file?)");
  return w.Take();
}

}  // namespace

TriangleMesh ParseStl(std::string_view bytes, const std::string& source) {
  if (bytes.empty()) throw Error(source + ": empty file");
  if (bytes.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50 * static_cast<uint64_t>(n)) return ParseBinary(bytes, n, source);
  }
  return ParseAscii(bytes, source);
}

TriangleMesh ReadStl(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path.string() + ": cannot open the STL file");
  std::ostringstream s;
  s << f.rdbuf();
  return ParseStl(s.str(), path.string());
}

TriangleMesh ClusterVertices(const TriangleMesh& mesh, double cell) {
  if (!(cell > 0)) return mesh;
  const int64_t nv = mesh.num_vertices();
  std::map<std::tuple<int64_t, int64_t, int64_t>, uint32_t> cells;
  std::vector<uint32_t> cluster(static_cast<size_t>(nv));
  std::vector<double> sum;
  std::vector<int> count;
  for (int64_t v = 0; v < nv; ++v) {
    const float* p = &mesh.positions[3 * static_cast<size_t>(v)];
    const auto key = std::make_tuple(static_cast<int64_t>(std::floor(p[0] / cell)),
                                     static_cast<int64_t>(std::floor(p[1] / cell)),
                                     static_cast<int64_t>(std::floor(p[2] / cell)));
    auto [it, inserted] = cells.try_emplace(key, static_cast<uint32_t>(count.size()));
    if (inserted) {
      sum.insert(sum.end(), {0.0, 0.0, 0.0});
      count.push_back(0);
    }
    const uint32_t c = it->second;
    cluster[static_cast<size_t>(v)] = c;
    for (int i = 0; i < 3; ++i) sum[3 * c + i] += p[i];
    ++count[c];
  }
  TriangleMesh out;
  out.positions.resize(sum.size());
  for (size_t c = 0; c < count.size(); ++c) {
    for (int i = 0; i < 3; ++i) {
      out.positions[3 * c + i] = static_cast<float>(sum[3 * c + i] / count[c]);
    }
  }
  std::set<std::array<uint32_t, 3>> seen;  // a triangle kept once, whatever its rotation
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t a = cluster[mesh.indices[t]], b = cluster[mesh.indices[t + 1]],
                   c = cluster[mesh.indices[t + 2]];
    if (a == b || b == c || a == c) continue;
    // Rotate so the smallest index comes first (keeps the winding).
    std::array<uint32_t, 3> k = {a, b, c};
    while (k[0] != std::min({a, b, c})) k = {k[1], k[2], k[0]};
    if (!seen.insert(k).second) continue;
    out.indices.insert(out.indices.end(), {a, b, c});
  }
  // Drop the clusters no triangle uses any more (renumbered in order of first use).
  std::vector<int64_t> remap(count.size(), -1);
  TriangleMesh packed;
  for (uint32_t& i : out.indices) {
    if (remap[i] < 0) {
      remap[i] = static_cast<int64_t>(packed.positions.size() / 3);
      packed.positions.insert(packed.positions.end(), &out.positions[3 * i],
                              &out.positions[3 * i] + 3);
    }
    i = static_cast<uint32_t>(remap[i]);
  }
  packed.indices = std::move(out.indices);
  return packed;
}

}  // namespace ikeer::curation::view
