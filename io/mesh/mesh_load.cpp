// Mesh loading through assimp: every primitive triangulated, node transforms
// baked in, vertices converted to double metres by the geometry options.
#include <assimp/Importer.hpp>
#include <assimp/commonMetaData.h>
#include <assimp/importerdesc.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "graspmap/io/ply_check.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "graspmap/io/mesh.hpp"

namespace graspmap::io {

namespace {

std::string lower_extension(const std::string& path) {
  size_t dot = path.rfind('.'), slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

// A PLY whose header declares vertices but no faces is a point cloud: assimp
// refuses it with a message about orphaned meshes, so read the header here.
// Returns the vertex count of a PLY without faces, or -1.
long long ply_point_cloud_vertices(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string line;
  if (!std::getline(f, line) || line.compare(0, 3, "ply") != 0) return -1;
  long long vertices = -1, faces = 0;
  for (int n = 0; n < 200 && std::getline(f, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") return vertices >= 0 && faces == 0 ? vertices : -1;
    std::istringstream in(line);
    std::string word, element;
    long long count = 0;
    if (in >> word >> element >> count && word == "element") {
      if (element == "vertex") vertices = count;
      if (element == "face") faces = count;
    }
  }
  return -1;
}

// Why assimp refused a file, in terms of the mesh when it can be told: an
// empty file, a PLY of points, a file with vertices but no faces.
void explain_refusal(const std::string& path) {
  {
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) throw std::runtime_error("cannot open mesh '" + path + "': no such file, or not readable");
    if (f.tellg() == 0) throw std::runtime_error("mesh '" + path + "' is empty (0 bytes)");
  }
  const std::string ext = lower_extension(path);
  if (ext == "ply") {
    long long n = ply_point_cloud_vertices(path);
    if (n == 0) throw std::runtime_error("mesh '" + path + "' is empty: no vertices, no triangles");
    if (n > 0)
      throw std::runtime_error("mesh '" + path + "' has no faces, only " + std::to_string(n) +
                               " points: it is a point cloud; read it with --reader cloud");
  }
  if (ext == "obj") {  // assimp refuses an OBJ under 16 bytes outright
    std::ifstream f(path, std::ios::binary);
    std::string line;
    uint64_t v = 0, faces = 0;
    while (std::getline(f, line)) v += line.rfind("v ", 0) == 0, faces += line.rfind("f ", 0) == 0;
    if (faces == 0 && v == 0) throw std::runtime_error("mesh '" + path + "' is empty: no vertices, no triangles");
  }
  // Without post-processing assimp keeps meshes that have no faces.
  Assimp::Importer raw;
  const aiScene* sc = raw.ReadFile(path, 0);
  if (!sc) return;
  uint64_t vertices = 0, faces = 0;
  for (unsigned i = 0; i < sc->mNumMeshes; ++i) {
    vertices += sc->mMeshes[i]->mNumVertices;
    for (unsigned f = 0; f < sc->mMeshes[i]->mNumFaces; ++f) faces += sc->mMeshes[i]->mFaces[f].mNumIndices >= 3;
  }
  if (faces == 0 && vertices == 0) throw std::runtime_error("mesh '" + path + "' is empty: no vertices, no triangles");
  if (faces == 0)
    throw std::runtime_error("mesh '" + path + "' has no faces, only " + std::to_string(vertices) +
                             " vertices: nothing to voxelise");
}

// A face of no indices (a PLY list of length 0, or faces a short body does
// not hold) names nothing, and assimp's pre-transform step types it as a
// polygon; the triangulation then finds no polygon and asserts (it aborts the
// process, found by tests/fuzz/fuzz_mesh.cpp). Such faces are dropped: the
// faces swap index arrays, so delete[] of the array still frees each one.
void drop_empty_faces(aiMesh& mesh) {
  unsigned kept = 0;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    if (mesh.mFaces[f].mNumIndices == 0) continue;
    if (kept != f) {
      std::swap(mesh.mFaces[kept].mNumIndices, mesh.mFaces[f].mNumIndices);
      std::swap(mesh.mFaces[kept].mIndices, mesh.mFaces[f].mIndices);
    }
    ++kept;
  }
  mesh.mNumFaces = kept;
}

}  // namespace

TriMesh load_mesh(const std::string& path, const GeometryOptions& geo) {
  Assimp::Importer imp;
  // Keep lines and points: we want to tell a point cloud from a broken mesh.
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices;
  auto refuse = [&] {
    explain_refusal(path);  // throws when it can say more than assimp
    std::string why = imp.GetErrorString();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    for (char& c : why)
      if (c == '\n' || c == '\r') c = ' ';
    throw std::runtime_error("cannot load mesh '" + path + "': " + (why.empty() ? "unreadable or unsupported" : why));
  };
  if (lower_extension(path) == "ply") check_ply_file(path, "mesh");
  // Read first, check the vertices as the file has them, then post-process:
  // joining identical vertices compares NaN coordinates and would silently
  // merge a NaN vertex into a finite one.
  const aiScene* sc = imp.ReadFile(path, 0);
  if (!sc) refuse();
  uint64_t nonfinite = 0;
  for (unsigned mi = 0; mi < sc->mNumMeshes; ++mi)
    for (unsigned v = 0; v < sc->mMeshes[mi]->mNumVertices; ++v) {
      const aiVector3D& p = sc->mMeshes[mi]->mVertices[v];
      nonfinite += !(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    }
  if (nonfinite > 0)
    throw std::runtime_error("mesh '" + path + "' has " + std::to_string(nonfinite) +
                             (nonfinite == 1 ? " vertex that is" : " vertices that are") + " NaN or infinite; fix the file");
  // A hostile file's faces can disagree with what its importer declares
  // (mPrimitiveTypes) or name vertices it does not have, and assimp's
  // triangulation then aborts the process (an ai_assert, not an error):
  // refuse a face past the vertices, drop the faces of no index, and set
  // the types from the faces left.
  for (unsigned mi = 0; mi < sc->mNumMeshes; ++mi) {
    aiMesh* mesh = sc->mMeshes[mi];
    drop_empty_faces(*mesh);
    unsigned types = 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      for (unsigned q = 0; q < face.mNumIndices; ++q)
        if (face.mIndices[q] >= mesh->mNumVertices)
          throw std::runtime_error("mesh '" + path + "' has a face with vertex index " +
                                   std::to_string(face.mIndices[q]) + " but only " +
                                   std::to_string(mesh->mNumVertices) + " vertices; fix the file");
      const unsigned n = face.mNumIndices;
      types |= n == 1 ? aiPrimitiveType_POINT : n == 2 ? aiPrimitiveType_LINE
               : n == 3 ? aiPrimitiveType_TRIANGLE : aiPrimitiveType_POLYGON;
    }
    mesh->mPrimitiveTypes = types;
  }
  sc = imp.ApplyPostProcessing(flags);
  if (!sc) refuse();
  TriMesh m;
  int fi = imp.GetImporterIndex(path.substr(path.rfind('.') == std::string::npos ? 0 : path.rfind('.')).c_str());
  if (fi >= 0 && imp.GetImporterInfo(size_t(fi))) m.format = imp.GetImporterInfo(size_t(fi))->mName;
  // Several importers share an extension (glTF 1 and 2 both take .gltf/.glb):
  // the one that read the file names its format in the scene's metadata.
  aiString source_format;
  if (sc->mMetaData && sc->mMetaData->Get(AI_METADATA_SOURCE_FORMAT, source_format) && source_format.length > 0) {
    std::string f = source_format.C_Str();
    std::string v;
    aiString version;
    if (sc->mMetaData->Get(AI_METADATA_SOURCE_FORMAT_VERSION, version) && version.length > 0) v = version.C_Str();
    m.format = v.empty() || f.find(v) != std::string::npos ? f : f + ", version " + v;
  }
  for (unsigned i = 0; i < sc->mNumMaterials; ++i) {
    aiString name;
    sc->mMaterials[i]->Get(AI_MATKEY_NAME, name);
    // assimp names the material it invents for a file without any
    // AI_DEFAULT_MATERIAL_NAME: that is no label of the user's.
    const std::string n = name.C_Str();
    m.material_names.push_back(n == AI_DEFAULT_MATERIAL_NAME ? std::string() : n);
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
                             " vertices that are not finite after units, scale and transform; use a smaller scale");
  if (m.triangles.empty()) {
    if (points > 0 || (!m.vertices.empty()))
      throw std::runtime_error("mesh '" + path + "' has no faces, only " + std::to_string(m.vertices.size()) +
                               (lower_extension(path) == "ply"
                                    ? (m.vertices.size() == 1 ? " point" : " points") +
                                          std::string(": it is a point cloud; read it with --reader cloud")
                                    : (m.vertices.size() == 1 ? " vertex" : " vertices") + std::string(": nothing to voxelise")));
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
