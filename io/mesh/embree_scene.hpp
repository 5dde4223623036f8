// One Embree 3 triangle scene: a device, a scene and its one triangle
// geometry, built and committed in the constructor and released together in
// the destructor. Shared by the voxeliser's orientation rays
// (voxelize_orient.cpp) and the depth images' casts (mesh_raycast.cpp).
#pragma once

#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

// How the scene is built, and the one line (std::runtime_error) each failure
// throws: `no_device` as it is, `no_buffers` and `refused` followed by
// Embree's own message.
struct EmbreeSceneSpec {
  const char* device_config = nullptr;  // rtcNewDevice's configuration string
  RTCSceneFlags flags = RTC_SCENE_FLAG_ROBUST;
  RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM;
  std::string no_device, no_buffers, refused;
};

class EmbreeScene {
 public:
  // The vertices go to Embree in float. `triangles` holds three vertex
  // indices each; null: a soup, every three consecutive vertices a triangle.
  EmbreeScene(const EmbreeSceneSpec& spec, const std::vector<Vec3>& vertices,
              const std::vector<std::array<uint32_t, 3>>* triangles);
  EmbreeScene(EmbreeScene&&) noexcept = default;
  EmbreeScene& operator=(EmbreeScene&& o) noexcept;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  ~EmbreeScene() = default;

  RTCScene scene() const { return scene_.get(); }

 private:
  struct ReleaseDevice {
    void operator()(RTCDevice d) const noexcept { rtcReleaseDevice(d); }
  };
  struct ReleaseScene {
    void operator()(RTCScene s) const noexcept { rtcReleaseScene(s); }
  };
  // Declared first, released last: the device reports into it until it goes.
  // On the heap, so that the address the device holds survives a move.
  std::unique_ptr<std::string> error_;
  std::unique_ptr<RTCDeviceTy, ReleaseDevice> device_;
  std::unique_ptr<RTCSceneTy, ReleaseScene> scene_;
};

// A ray from o along dir over (tnear, infinity), no hit yet, for rtcIntersect1.
RTCRayHit embree_ray(const Vec3& o, const Vec3& dir, float tnear);

}  // namespace graspmap::io
