// PNG encoding with libpng, written to memory through a custom write callback. libpng reports
// errors by longjmp to the setjmp point below; nothing with a destructor lives between the two.
#include "labelmesh/io/encode_png.h"

#include <png.h>

#include <csetjmp>

namespace labelmesh::io {
namespace {

void append_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}

void no_flush(png_structp) {}

// Runs libpng; returns false when libpng signalled an error.
bool encode(const RgbImage& image, std::string* out, std::vector<png_bytep>* rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, append_bytes, no_flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  png_write_image(png, rows->data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

StatusOr<std::string> encode_png(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0) {
    return InvalidArgument("encode_png: image size " + std::to_string(image.width) + "x" +
                           std::to_string(image.height) + " is not positive");
  }
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(image.width);
  if (image.rgb.size() != row_bytes * static_cast<std::size_t>(image.height)) {
    return InvalidArgument("encode_png: " + std::to_string(image.rgb.size()) + " bytes for a " +
                           std::to_string(image.width) + "x" + std::to_string(image.height) + " RGB image");
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (std::size_t y = 0; y < rows.size(); ++y) {
    rows[y] = const_cast<png_bytep>(image.rgb.data() + y * row_bytes);  // libpng only reads them
  }
  std::string out;
  out.reserve(image.rgb.size() / 4 + 1024);
  if (!encode(image, &out, &rows)) return InternalError("encode_png: libpng failed");
  return out;
}

}  // namespace labelmesh::io
