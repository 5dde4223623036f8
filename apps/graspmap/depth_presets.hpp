// The camera presets of `graspmap depthmap`: the command's help names them
// and the depthmap module (apps/modules/depthmap.cpp) resolves them.
#pragma once

#include <string>

namespace graspmap::app {

struct DepthCameraPreset {
  const char* name;
  int width, height;
  double fx, fy, cx, cy;
  const char* what;
};

// PhoXi S as used to train GQ-CNN 4.0 (Dex-Net 4.0); PrimeSense Carmine 1.08 (Dex-Net 2.0).
inline constexpr DepthCameraPreset kDepthCameraPresets[] = {
    {"phoxi", 516, 386, 552.5, 552.5, 255.5, 191.75, "Photoneo PhoXi S, as used to train GQ-CNN 4.0"},
    {"primesense", 640, 480, 525.0, 525.0, 319.5, 239.5, "PrimeSense Carmine 1.08, as used to train GQ-CNN 2.0"},
};

// The presets' names, comma separated.
inline std::string depth_presets_help() {
  std::string s;
  for (const DepthCameraPreset& p : kDepthCameraPresets) s += std::string(s.empty() ? "" : ", ") + p.name;
  return s;
}

}  // namespace graspmap::app
