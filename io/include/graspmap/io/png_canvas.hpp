// A tiny RGB canvas for line charts (the benchmark plots, simulate's
// calibration.png): lines, rectangles, a 5x7 font, encoded as PNG through
// png_write.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace graspmap::io {

struct Rgb {
  uint8_t r = 255, g = 255, b = 255;
};

class Canvas {
 public:
  Canvas(int w, int h, Rgb bg = {});
  int width() const { return w_; }
  int height() const { return h_; }
  void set(int x, int y, Rgb c);
  void line(double x0, double y0, double x1, double y1, Rgb c, int thick = 1, int dash = 0);
  void rect(int x0, int y0, int x1, int y1, Rgb c);  // filled
  // 5x7 bitmap text (upper case; lower case is drawn as upper case), scale s.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 2);
  int text_width(const std::string& s, int scale = 2) const { return int(s.size()) * 6 * scale; }
  // The canvas as an 8-bit RGB PNG.
  std::string png() const;
  // Writes png() to `path`; false on an I/O error.
  bool write_png(const std::string& path) const;

 private:
  int w_, h_;
  std::vector<uint8_t> px_;
};

}  // namespace graspmap::io
