// The map's colour map: viridis (perceptually uniform, readable in grey and by
// colour-blind readers), 17 anchors from matplotlib's table, interpolated
// linearly; scores are clamped to [0, 1] first. Used by map.ply and map.ot.
#pragma once

#include <array>
#include <cstdint>

namespace graspmap::io {

std::array<uint8_t, 3> viridis(double score);

}  // namespace graspmap::io
