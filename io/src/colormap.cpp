#include "graspmap/io/colormap.hpp"

#include <cmath>

namespace graspmap::io {

std::array<uint8_t, 3> viridis(double s) {
  // matplotlib viridis at 0, 1/16, ..., 1 (0-255).
  static const uint8_t kAnchors[17][3] = {
      {68, 1, 84},    {72, 21, 103},  {72, 38, 119},  {69, 55, 129},  {63, 71, 136},
      {57, 85, 140},  {50, 100, 142}, {45, 113, 142}, {39, 127, 142}, {34, 140, 141},
      {31, 154, 138}, {37, 167, 133}, {57, 180, 122}, {87, 191, 106}, {122, 202, 85},
      {165, 211, 59}, {253, 231, 37}};
  if (!(s > 0)) s = 0;  // NaN too
  if (s > 1) s = 1;
  double x = s * 16.0;
  int i = int(std::floor(x));
  if (i >= 16) i = 15;
  double t = x - double(i);
  std::array<uint8_t, 3> c;
  for (int a = 0; a < 3; ++a) {
    double v = double(kAnchors[i][a]) + t * (double(kAnchors[i + 1][a]) - double(kAnchors[i][a]));
    c[size_t(a)] = uint8_t(std::lround(v));
  }
  return c;
}

}  // namespace graspmap::io
