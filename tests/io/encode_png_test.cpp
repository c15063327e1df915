// encode_png: a PNG stream with the right header and size, decodable by an independent reader
// (VTK's vtkPNGReader through the system python), and clear errors on bad sizes.
#include "labelmesh/io/encode_png.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace labelmesh::io {
namespace {

std::uint32_t be32(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

TEST(EncodePng, HeaderSizeAndPixelsReadBackByVtk) {
  RgbImage img;
  img.width = 5;
  img.height = 3;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) img.rgb.insert(img.rgb.end(), {std::uint8_t(40 * x), std::uint8_t(100 * y), 7});
  auto png = encode_png(img);
  ASSERT_TRUE(png.ok()) << png.status().message();
  ASSERT_GT(png->size(), 33u);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png->substr(12, 4), "IHDR");
  EXPECT_EQ(be32(*png, 16), 5u);
  EXPECT_EQ(be32(*png, 20), 3u);
  const std::string path = (std::filesystem::temp_directory_path() / ("labelmesh_png_" + std::to_string(::getpid()) + ".png")).string();
  std::ofstream(path, std::ios::binary) << *png;
  // Pixel (4, 2) from the top-left; VTK's rows start at the bottom.
  const std::string cmd = std::string(LABELMESH_SYSTEM_PYTHON) +
                          " -c \"import vtk; r=vtk.vtkPNGReader(); r.SetFileName('" + path +
                          "'); r.Update(); i=r.GetOutput(); print(i.GetDimensions()[:2],"
                          " [int(i.GetScalarComponentAsDouble(4, 0, 0, c)) for c in range(3)])\" 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  std::filesystem::remove(path);
  EXPECT_EQ(out, "(5, 3) [160, 200, 7]\n");
}

TEST(EncodePng, RejectsBadSizes) {
  RgbImage img;
  img.width = 4;
  img.height = 4;
  img.rgb.assign(10, 0);
  auto r = encode_png(img);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("10 bytes for a 4x4"), std::string::npos);
  img.width = 0;
  EXPECT_FALSE(encode_png(img).ok());
}

}  // namespace
}  // namespace labelmesh::io
