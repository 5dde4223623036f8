// Triangle meshes built by hand in tests: vertices, triangles (material 0),
// quads and whole meshes appended.
#pragma once

#include <cstdint>

#include "graspmap/io/mesh.hpp"

namespace graspmap::test {

struct MeshBuilder {
  io::TriMesh m;
  uint32_t v(Vec3 p) {
    m.vertices.push_back(p);
    return uint32_t(m.vertices.size() - 1);
  }
  void tri(uint32_t a, uint32_t b, uint32_t c) {
    m.triangles.push_back({a, b, c});
    m.material.push_back(0);
  }
  void quad(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {  // a b c d in order around
    const uint32_t ia = v(a), ib = v(b), ic = v(c), id = v(d);
    tri(ia, ib, ic), tri(ia, ic, id);
  }
  void append(const io::TriMesh& o) {
    const uint32_t base = uint32_t(m.vertices.size());
    m.vertices.insert(m.vertices.end(), o.vertices.begin(), o.vertices.end());
    for (auto t : o.triangles) tri(t[0] + base, t[1] + base, t[2] + base);
  }
};

}  // namespace graspmap::test
