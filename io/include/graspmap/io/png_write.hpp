// PNG encoding through libpng, into memory (so the bytes can go through an
// AtomicFile or an exporter's output sink): 8-bit RGB pictures, 8-bit grey
// masks and 16-bit grey depth images.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace graspmap::io {

// `pixels` row-major, top row first: 3 bytes per pixel (rgb), 1 (grey8) or
// one uint16 per pixel (grey16). Throws std::runtime_error on a size mismatch.
std::string encode_png_rgb(uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb);
std::string encode_png_grey8(uint32_t width, uint32_t height, const std::vector<uint8_t>& grey);
std::string encode_png_grey16(uint32_t width, uint32_t height, const std::vector<uint16_t>& grey);

}  // namespace graspmap::io
