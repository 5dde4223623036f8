// MeshScene: one EmbreeScene (one device thread, robust, high-quality build), nearest-hit queries.
#include "graspmap/io/mesh_raycast.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include "embree_scene.hpp"

namespace graspmap::io {

struct MeshScene::Impl {
  Vec3 origin;  // subtracted from every vertex and ray origin
  std::vector<Vec3> vertices;                      // relative to origin, double
  std::vector<std::array<uint32_t, 3>> triangles;  // for the double refinement of t
  std::optional<EmbreeScene> embree;
};

MeshScene::MeshScene(const TriMesh& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (mesh.triangles.empty()) throw std::runtime_error("the mesh has no triangles to cast rays against");
  Vec3 lo, hi;
  mesh_bounds(mesh, lo, hi);
  m.origin = 0.5 * (lo + hi);
  EmbreeSceneSpec spec;
  spec.device_config = "threads=1";
  spec.quality = RTC_BUILD_QUALITY_HIGH;
  spec.no_device = "Embree could not create a device";
  spec.no_buffers = "Embree could not allocate the mesh buffers: ";
  spec.refused = "Embree refused the mesh: ";
  m.vertices.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) m.vertices.push_back(v - m.origin);
  m.triangles = mesh.triangles;
  m.embree.emplace(spec, m.vertices, &m.triangles);
}

MeshScene::~MeshScene() = default;

MeshHit MeshScene::cast(const Vec3& origin, const Vec3& dir) const {
  const Vec3 o = origin - impl_->origin;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = embree_ray(o, dir, 0.0f);
  rtcIntersect1(impl_->embree->scene(), &ctx, &rh);
  MeshHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  // Embree finds the triangle in float; t is recomputed in double against
  // that triangle's plane, so a plane's depth is exact to double rounding.
  out.hit = true;
  out.t = rh.ray.tfar;
  const auto& tri = impl_->triangles[rh.hit.primID];
  const Vec3 a = impl_->vertices[tri[0]], b = impl_->vertices[tri[1]], c = impl_->vertices[tri[2]];
  const Vec3 n = cross(b - a, c - a);
  const double dn = dot(n, dir);
  if (dn != 0) {
    const double t = dot(n, a - o) / dn;
    if (t > 0 && std::isfinite(t)) out.t = t;
  }
  return out;
}

}  // namespace graspmap::io
