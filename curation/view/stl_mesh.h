// Triangle meshes from STL files (the format robot vendors ship visual meshes in), for the
// browser viewer (curation/view/view_page.h).
//
//   const TriangleMesh mesh = ReadStl("meshes/pelvis.STL");            // welded, indexed
//   const TriangleMesh small = ClusterVertices(mesh, 0.002);           // ~2 mm detail
//
// Binary or ASCII is decided by the size, never by a leading "solid": a binary file is exactly
// 84 + 50·n bytes with n the triangle count at offset 80 (many binary exporters, Unitree's
// among them, start the 80-byte header with the word "solid"). Anything else is parsed as ASCII
// (`facet ... outer loop vertex x y z ×3 endloop endfacet`). Errors name the file and what is
// wrong (an empty file, a truncated binary, a malformed ASCII token, a non-finite coordinate).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::curation::view {

struct TriangleMesh {
  std::vector<float> positions;   // x, y, z per vertex (the file's units, metres for URDFs)
  std::vector<uint32_t> indices;  // three per triangle, counter-clockwise as in the file
  int64_t num_vertices() const { return static_cast<int64_t>(positions.size() / 3); }
  int64_t num_triangles() const { return static_cast<int64_t>(indices.size() / 3); }
};

// Reads an STL file; identical vertices are welded into one (STL repeats every corner).
TriangleMesh ReadStl(const std::filesystem::path& path);
// The same from bytes in memory; `source` names them in errors.
TriangleMesh ParseStl(std::string_view bytes, const std::string& source);

// Simplification by vertex clustering (Rossignac & Borrel 1993): vertices are snapped to a grid
// of `cell` metres, each occupied cell becomes one vertex at the mean of its members, and
// triangles that collapse (two corners in one cell) or repeat are dropped. Deterministic (cells
// are numbered in order of first use). cell <= 0 returns the mesh unchanged.
TriangleMesh ClusterVertices(const TriangleMesh& mesh, double cell);

}  // namespace ikeer::curation::view
