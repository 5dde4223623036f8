#include "embree_scene.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace graspmap::io {

namespace {

// Keeps the first error only: the later ones usually follow from it.
void record_error(void* user, RTCError, const char* str) {
  auto* e = static_cast<std::string*>(user);
  if (e->empty()) *e = str ? str : "unknown Embree error";
}

struct ReleaseGeometry {
  void operator()(RTCGeometry g) const noexcept { rtcReleaseGeometry(g); }
};

}  // namespace

EmbreeScene::EmbreeScene(const EmbreeSceneSpec& spec, const std::vector<Vec3>& vertices,
                         const std::vector<std::array<uint32_t, 3>>* triangles)
    : error_(std::make_unique<std::string>()) {
  device_.reset(rtcNewDevice(spec.device_config));
  if (!device_) throw std::runtime_error(spec.no_device);
  rtcSetDeviceErrorFunction(device_.get(), record_error, error_.get());
  scene_.reset(rtcNewScene(device_.get()));
  rtcSetSceneFlags(scene_.get(), spec.flags);
  rtcSetSceneBuildQuality(scene_.get(), spec.quality);
  std::unique_ptr<RTCGeometryTy, ReleaseGeometry> geom(rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), vertices.size()));
  const size_t n = triangles ? triangles->size() : vertices.size() / 3;
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), n));
  if (!vb || !ib) throw std::runtime_error(spec.no_buffers + *error_);
  for (size_t i = 0; i < vertices.size(); ++i)
    vb[3 * i] = float(vertices[i].x), vb[3 * i + 1] = float(vertices[i].y), vb[3 * i + 2] = float(vertices[i].z);
  if (triangles) {
    for (size_t t = 0; t < n; ++t)
      for (size_t c = 0; c < 3; ++c) ib[3 * t + c] = (*triangles)[t][c];
  } else {
    for (size_t c = 0; c < 3 * n; ++c) ib[c] = unsigned(c);
  }
  rtcCommitGeometry(geom.get());
  rtcAttachGeometry(scene_.get(), geom.get());
  geom.reset();  // the scene holds it now
  rtcCommitScene(scene_.get());
  if (!error_->empty()) throw std::runtime_error(spec.refused + *error_);
}

// The old scene goes first, then its device, then the string it reports
// into (the members' default order would free the string first).
EmbreeScene& EmbreeScene::operator=(EmbreeScene&& o) noexcept {
  scene_ = std::move(o.scene_);
  device_ = std::move(o.device_);
  error_ = std::move(o.error_);
  return *this;
}

RTCRayHit embree_ray(const Vec3& o, const Vec3& dir, float tnear) {
  RTCRayHit rh{};
  rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(dir.x), rh.ray.dir_y = float(dir.y), rh.ray.dir_z = float(dir.z);
  rh.ray.tnear = tnear;
  rh.ray.tfar = INFINITY;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace graspmap::io
