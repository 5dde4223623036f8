#include "graspmap/io/png_write.hpp"

#include <png.h>

#include <csetjmp>
#include <stdexcept>
#include <utility>

namespace graspmap::io {

namespace {

struct Sink {
  std::string bytes;
  bool failed = false;
};

// No C++ exception may cross libpng's C frames: errors go through its longjmp.
void on_write(png_structp p, png_bytep data, png_size_t n) {
  auto* s = static_cast<Sink*>(png_get_io_ptr(p));
  try {
    s->bytes.append(reinterpret_cast<const char*>(data), n);
  } catch (...) {
    s->failed = true;
    png_error(p, "out of memory");
  }
}
void on_flush(png_structp) {}
void on_warning(png_structp, png_const_charp) {}

// rows: pointers to `height` rows of `row_bytes` each, already big-endian for 16 bit.
std::string encode(uint32_t w, uint32_t h, int colour_type, int depth, const uint8_t* data, size_t row_bytes) {
  Sink out;
  png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, on_warning);
  if (!p) throw std::runtime_error("PNG encoder: out of memory");
  png_infop info = png_create_info_struct(p);
  if (!info || setjmp(png_jmpbuf(p))) {
    png_destroy_write_struct(&p, &info);
    throw std::runtime_error("PNG encoder failed (out of memory?)");
  }
  {
    png_set_write_fn(p, &out, on_write, on_flush);
    png_set_IHDR(p, info, w, h, depth, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(p, 6);
    png_write_info(p, info);
    for (uint32_t y = 0; y < h; ++y) png_write_row(p, const_cast<png_bytep>(data + size_t(y) * row_bytes));
    png_write_end(p, nullptr);
  }
  png_destroy_write_struct(&p, &info);
  return std::move(out.bytes);
}

void check(uint32_t w, uint32_t h, size_t have, size_t per_pixel) {
  if (w == 0 || h == 0 || have != size_t(w) * size_t(h) * per_pixel)
    throw std::runtime_error("PNG encoder: " + std::to_string(w) + " x " + std::to_string(h) +
                             " image with the wrong number of samples (internal error)");
}

}  // namespace

std::string encode_png_rgb(uint32_t w, uint32_t h, const std::vector<uint8_t>& rgb) {
  check(w, h, rgb.size(), 3);
  return encode(w, h, PNG_COLOR_TYPE_RGB, 8, rgb.data(), size_t(w) * 3);
}

std::string encode_png_grey8(uint32_t w, uint32_t h, const std::vector<uint8_t>& g) {
  check(w, h, g.size(), 1);
  return encode(w, h, PNG_COLOR_TYPE_GRAY, 8, g.data(), w);
}

std::string encode_png_grey16(uint32_t w, uint32_t h, const std::vector<uint16_t>& g) {
  check(w, h, g.size(), 1);
  std::vector<uint8_t> be(g.size() * 2);
  for (size_t n = 0; n < g.size(); ++n) be[2 * n] = uint8_t(g[n] >> 8), be[2 * n + 1] = uint8_t(g[n] & 0xff);
  return encode(w, h, PNG_COLOR_TYPE_GRAY, 16, be.data(), size_t(w) * 2);
}

}  // namespace graspmap::io
