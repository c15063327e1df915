// Helpers for the io reader tests: a temporary directory and ITK-written fixtures.
#pragma once

#include <itkGDCMImageIOFactory.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <string>
#include <vector>

namespace labelmesh::io::testing {

// A fresh directory under the system temp dir, removed with its content on destruction.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("labelmesh_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" +
             std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void register_itk_writers() {
  static std::once_flag once;
  std::call_once(once, [] {
    itk::NiftiImageIOFactory::RegisterOneFactory();
    itk::NrrdImageIOFactory::RegisterOneFactory();
    itk::MetaImageIOFactory::RegisterOneFactory();
    itk::GDCMImageIOFactory::RegisterOneFactory();
  });
}

// Physical frame of a fixture.
struct Frame {
  std::array<double, 3> spacing{1, 1, 1};
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, columns = axes
};

// Writes a 3D image of pixel type T with ITK; values in x-fastest order.
template <class T>
void write_itk_image(const std::string& path, const std::array<std::size_t, 3>& dims,
                     const std::vector<T>& values, const Frame& frame = {}, bool compress = true) {
  register_itk_writers();
  using Image = itk::Image<T, 3>;
  auto image = Image::New();
  typename Image::SizeType size;
  for (int d = 0; d < 3; ++d) size[d] = dims[d];
  image->SetRegions(typename Image::RegionType(size));
  typename Image::SpacingType sp;
  typename Image::PointType org;
  typename Image::DirectionType dir;
  for (int d = 0; d < 3; ++d) {
    sp[d] = frame.spacing[d];
    org[d] = frame.origin[d];
    for (int c = 0; c < 3; ++c) dir[d][c] = frame.direction[d * 3 + c];
  }
  image->SetSpacing(sp);
  image->SetOrigin(org);
  image->SetDirection(dir);
  image->Allocate();
  std::copy(values.begin(), values.end(), image->GetBufferPointer());
  auto writer = itk::ImageFileWriter<Image>::New();
  writer->SetFileName(path);
  writer->SetInput(image);
  writer->SetUseCompression(compress);
  writer->Update();
}

inline std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace labelmesh::io::testing
