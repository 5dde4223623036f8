// MeshScene: one Embree triangle geometry, robust build, nearest-hit queries.
#include "graspmap/io/mesh_raycast.hpp"

#include <embree3/rtcore.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>
#include <stdexcept>
#include <string>

namespace graspmap::io {

struct MeshScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Vec3 origin;  // subtracted from every vertex and ray origin
  std::vector<Vec3> vertices;                      // relative to origin, double
  std::vector<std::array<uint32_t, 3>> triangles;  // for the double refinement of t
  std::string error;
};

namespace {
void on_error(void* user, RTCError, const char* str) {
  auto* e = static_cast<std::string*>(user);
  if (e->empty()) *e = str ? str : "unknown Embree error";
}
}  // namespace

MeshScene::MeshScene(const TriMesh& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (mesh.triangles.empty()) throw std::runtime_error("the mesh has no triangles to cast rays against");
  Vec3 lo, hi;
  mesh_bounds(mesh, lo, hi);
  m.origin = 0.5 * (lo + hi);
  m.device = rtcNewDevice("threads=1");
  if (!m.device) throw std::runtime_error("Embree could not create a device");
  rtcSetDeviceErrorFunction(m.device, on_error, &m.error);
  m.scene = rtcNewScene(m.device);
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), mesh.vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), mesh.triangles.size()));
  if (!vb || !ib) {
    rtcReleaseGeometry(g);
    throw std::runtime_error("Embree could not allocate the mesh buffers: " + m.error);
  }
  m.vertices.reserve(mesh.vertices.size());
  m.triangles = mesh.triangles;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    Vec3 p = mesh.vertices[i] - m.origin;
    m.vertices.push_back(p);
    vb[3 * i] = float(p.x), vb[3 * i + 1] = float(p.y), vb[3 * i + 2] = float(p.z);
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ib[3 * t + c] = mesh.triangles[t][c];
  rtcCommitGeometry(g);
  rtcAttachGeometry(m.scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(m.scene);
  if (!m.error.empty()) throw std::runtime_error("Embree refused the mesh: " + m.error);
}

MeshScene::~MeshScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

MeshHit MeshScene::cast(const Vec3& origin, const Vec3& dir) const {
  const Vec3 o = origin - impl_->origin;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(dir.x), rh.ray.dir_y = float(dir.y), rh.ray.dir_z = float(dir.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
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
