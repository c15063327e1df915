// PNG encoding of an 8-bit RGB raster in memory (libpng), for pictures embedded in reports.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "labelmesh/core/status.h"

namespace labelmesh::io {

// An 8-bit RGB image: pixel (x, y) is rgb[3 * (x + width * y) + c], row 0 at the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // 3 * width * height bytes
};

// Encodes `image` as a PNG file's bytes (8-bit RGB, zlib level 6). kInvalidArgument when the
// size is not positive or rgb has not 3 * width * height bytes; kInternal if libpng fails.
StatusOr<std::string> encode_png(const RgbImage& image);

}  // namespace labelmesh::io
