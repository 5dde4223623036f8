// Mesh loading through assimp: every primitive triangulated, node transforms
// baked in, vertices converted to double metres by the geometry options.
#include <assimp/Importer.hpp>
#include <assimp/importerdesc.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <stdexcept>

#include "graspmap/io/mesh.hpp"

namespace graspmap::io {

TriMesh load_mesh(const std::string& path, const GeometryOptions& geo) {
  Assimp::Importer imp;
  // Keep lines and points: we want to tell a point cloud from a broken mesh.
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices;
  const aiScene* sc = imp.ReadFile(path, flags);
  if (!sc) {
    std::string why = imp.GetErrorString();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    for (char& c : why)
      if (c == '\n' || c == '\r') c = ' ';
    throw std::runtime_error("cannot load mesh '" + path + "': " + (why.empty() ? "unreadable or unsupported" : why));
  }
  TriMesh m;
  int fi = imp.GetImporterIndex(path.substr(path.rfind('.') == std::string::npos ? 0 : path.rfind('.')).c_str());
  if (fi >= 0 && imp.GetImporterInfo(size_t(fi))) m.format = imp.GetImporterInfo(size_t(fi))->mName;
  for (unsigned i = 0; i < sc->mNumMaterials; ++i) {
    aiString name;
    sc->mMaterials[i]->Get(AI_MATKEY_NAME, name);
    m.material_names.emplace_back(name.C_Str());
  }
  if (m.material_names.empty()) m.material_names.emplace_back("");
  uint64_t points = 0, bad = 0;
  for (unsigned mi = 0; mi < sc->mNumMeshes; ++mi) {
    const aiMesh* am = sc->mMeshes[mi];
    uint32_t base = uint32_t(m.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      Vec3 q = apply_geometry(geo, Vec3{double(p.x), double(p.y), double(p.z)});
      if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))) ++bad;
      m.vertices.push_back(q);
    }
    uint32_t mat = am->mMaterialIndex < m.material_names.size() ? am->mMaterialIndex : 0;
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) {
        points += face.mNumIndices == 1;
        continue;
      }
      m.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
      m.material.push_back(mat);
    }
    if (am->mNumFaces == 0) points += am->mNumVertices;
  }
  if (bad > 0)
    throw std::runtime_error("mesh '" + path + "' has " + std::to_string(bad) +
                             " vertices that are NaN or infinite; fix the file");
  if (m.triangles.empty()) {
    if (points > 0 || (!m.vertices.empty()))
      throw std::runtime_error("mesh '" + path + "' has no faces, only " + std::to_string(m.vertices.size()) +
                               " points: it is a point cloud; read it with --reader cloud");
    throw std::runtime_error("mesh '" + path + "' is empty: no triangles");
  }
  return m;
}

void mesh_bounds(const TriMesh& m, Vec3& lo, Vec3& hi) {
  lo = {INFINITY, INFINITY, INFINITY};
  hi = {-INFINITY, -INFINITY, -INFINITY};
  for (const auto& t : m.triangles)
    for (uint32_t v : t) {
      const Vec3& p = m.vertices[v];
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
}

}  // namespace graspmap::io
