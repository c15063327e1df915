// Tests of read_label_image: round-trips through ITK writers, the physical frame, bad inputs,
// DICOM series and the real segmentations of tests/data.
#include "labelmesh/io/read_label_image.h"

#include <gtest/gtest.h>
#include <itkGDCMImageIO.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkRGBPixel.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

#include "read_test_util.h"

namespace labelmesh::io {
namespace {

using testing::Frame;
using testing::TempDir;
using testing::write_itk_image;

constexpr std::array<std::size_t, 3> kDims{5, 4, 3};

// Pattern for a fixture: voxel n gets one of a few label values, background included.
template <class T>
std::vector<T> pattern(const std::vector<T>& palette, std::size_t n = 60) {
  std::vector<T> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = palette[(i * 7 + i / 5) % palette.size()];
  return v;
}

template <class T>
void expect_round_trip(const std::string& ext, const std::vector<T>& palette,
                       const std::string& pixel_type) {
  TempDir dir;
  const std::string path = dir.file("img" + ext);
  const auto values = pattern(palette);
  Frame frame;
  frame.spacing = {0.5, 0.75, 2.0};
  frame.origin = {-3.5, 12.25, 100.0};
  write_itk_image<T>(path, kDims, values, frame);
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->pixel_type, pixel_type) << path;
  EXPECT_EQ(img->volume.dims, (std::array<std::int64_t, 3>{5, 4, 3}));
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(img->volume.spacing[d], frame.spacing[d], 1e-6);
    EXPECT_NEAR(img->volume.origin[d], frame.origin[d], 1e-5);
  }
  ASSERT_EQ(img->volume.labels.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    ASSERT_EQ(img->volume.labels[i], static_cast<Label>(values[i])) << path << " voxel " << i;
  EXPECT_TRUE(img->table.empty());
}

TEST(ReadLabelImage, RoundTripEveryPixelTypeAndFormat) {
  for (const std::string ext : {".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd"}) {
    SCOPED_TRACE(ext);
    expect_round_trip<std::uint8_t>(ext, {0, 1, 7, 255}, "uint8");
    expect_round_trip<std::int16_t>(ext, {0, 3, 1605, 32767}, "int16");
    expect_round_trip<std::uint16_t>(ext, {0, 2, 40000, 65535}, "uint16");
    expect_round_trip<std::int32_t>(ext, {0, 5, 100000, std::numeric_limits<std::int32_t>::max()},
                                    "int32");
    expect_round_trip<std::uint32_t>(ext, {0, 9, 2147483647u}, "uint32");
    expect_round_trip<float>(ext, {0.f, 1.f, 84.f, 1605.f}, "float32");
    expect_round_trip<double>(ext, {0.0, 4.0, 2147483647.0}, "float64");
  }
  expect_round_trip<std::int8_t>(".nrrd", {0, 1, 127}, "int8");
  // 64-bit integers are accepted when every value fits the label range.
  expect_round_trip<std::int64_t>(".nrrd", {0, 1, 2147483647}, "int64");
  expect_round_trip<std::uint64_t>(".nii.gz", {0, 6, 2147483647}, "uint64");
}

TEST(ReadLabelImage, MetaImageWithSeparateRawFile) {
  TempDir dir;
  const std::string path = dir.file("img.mhd");
  const auto values = pattern<std::uint16_t>({0, 12, 13});
  write_itk_image<std::uint16_t>(path, kDims, values, {}, false);
  ASSERT_TRUE(std::filesystem::exists(dir.file("img.raw")) ||
              std::filesystem::exists(dir.file("img.zraw")));
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->volume.labels, std::vector<Label>(values.begin(), values.end()));
}

TEST(ReadLabelImage, ObliqueDirectionAndAnisotropicSpacingPreserved) {
  // Rotation by 30 degrees about z followed by 20 degrees about x, with a flipped axis.
  const double a = 30 * M_PI / 180, b = 20 * M_PI / 180;
  const double rz[9] = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  const double rx[9] = {1, 0, 0, 0, std::cos(b), -std::sin(b), 0, std::sin(b), std::cos(b)};
  Frame frame;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += rx[r * 3 + k] * rz[k * 3 + c];
      frame.direction[r * 3 + c] = (c == 2 ? -s : s);  // flip the third axis: determinant -1
    }
  frame.spacing = {0.4, 1.3, 3.7};
  frame.origin = {-120.5, 33.25, -7.125};
  for (const std::string ext : {".nii.gz", ".nrrd", ".mha"}) {
    SCOPED_TRACE(ext);
    TempDir dir;
    const std::string path = dir.file("oblique" + ext);
    write_itk_image<std::uint8_t>(path, kDims, pattern<std::uint8_t>({0, 1, 2}), frame);
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    // NIfTI stores the frame in single precision.
    const double tol = ext == ".nii.gz" ? 2e-5 : 1e-9;
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(img->volume.direction[k], frame.direction[k], tol);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(img->volume.spacing[d], frame.spacing[d], tol);
      EXPECT_NEAR(img->volume.origin[d], frame.origin[d], tol * 100);
    }
    EXPECT_NEAR(img->volume.direction_determinant(), -1.0, 1e-4);
    // Far corner voxel lands where the frame puts it.
    const Vec3 p = img->volume.index_to_physical(4, 3, 2);
    for (int r = 0; r < 3; ++r) {
      double expect = frame.origin[r];
      const double idx[3] = {4, 3, 2};
      for (int c = 0; c < 3; ++c) expect += frame.direction[r * 3 + c] * frame.spacing[c] * idx[c];
      EXPECT_NEAR(p[r], expect, 1e-3);
    }
  }
}

TEST(ReadLabelImage, ValidEdgeCases) {
  TempDir dir;
  {  // a single label and no background at all
    const std::string path = dir.file("single.nii.gz");
    write_itk_image<std::uint8_t>(path, kDims, std::vector<std::uint8_t>(60, 7));
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(std::set<Label>(img->volume.labels.begin(), img->volume.labels.end()),
              std::set<Label>{7});
  }
  {  // sparse label values
    const std::string path = dir.file("sparse.nrrd");
    write_itk_image<std::uint16_t>(path, kDims, pattern<std::uint16_t>({0, 3, 1605}));
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(std::set<Label>(img->volume.labels.begin(), img->volume.labels.end()),
              (std::set<Label>{0, 3, 1605}));
  }
  {  // 4D image with exactly one volume is squeezed to 3D
    using Image4 = itk::Image<std::uint8_t, 4>;
    testing::register_itk_writers();
    auto image = Image4::New();
    Image4::SizeType size = {{3, 4, 5, 1}};
    image->SetRegions(Image4::RegionType(size));
    Image4::SpacingType sp;
    sp[0] = 0.5;
    sp[1] = 0.6;
    sp[2] = 0.7;
    sp[3] = 1.0;
    image->SetSpacing(sp);
    image->Allocate();
    std::iota(image->GetBufferPointer(), image->GetBufferPointer() + 60, std::uint8_t{0});
    auto writer = itk::ImageFileWriter<Image4>::New();
    const std::string path = dir.file("one_volume.nii.gz");
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img->volume.dims, (std::array<std::int64_t, 3>{3, 4, 5}));
    EXPECT_NEAR(img->volume.spacing[2], 0.7, 1e-6);
    for (std::size_t i = 0; i < 60; ++i) ASSERT_EQ(img->volume.labels[i], static_cast<Label>(i));
  }
}

// Expects a failure with `code` whose one-line message starts with the path and holds `needle`.
void expect_error(const std::string& path, StatusCode code, const std::string& needle) {
  auto img = read_label_image(path);
  ASSERT_FALSE(img.ok()) << path << " was accepted";
  EXPECT_EQ(img.status().code(), code) << img.status().message();
  const std::string& m = img.status().message();
  EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
  EXPECT_NE(m.find(needle), std::string::npos) << "'" << needle << "' not in: " << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

TEST(ReadLabelImage, MissingAndUnreadableFiles) {
  TempDir dir;
  expect_error(dir.file("nope.nii.gz"), StatusCode::kIoError, "no such file");
  const std::string garbage = dir.file("garbage.nii");
  testing::write_bytes(garbage, std::string(1000, 'x'));
  auto img = read_label_image(garbage);
  ASSERT_FALSE(img.ok());
  EXPECT_EQ(img.status().message().rfind(garbage + ": ", 0), 0u) << img.status().message();
  // A detached NRRD header whose data file is gone.
  const std::string nhdr = dir.file("detached.nhdr");
  write_itk_image<std::uint8_t>(nhdr, kDims, std::vector<std::uint8_t>(60, 1));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    if (entry.path().filename().string().rfind("detached.raw", 0) == 0)
      std::filesystem::remove(entry.path());
  auto detached = read_label_image(nhdr);
  ASSERT_FALSE(detached.ok());
  EXPECT_EQ(detached.status().message().rfind(nhdr + ": ", 0), 0u) << detached.status().message();
  // An empty directory is no DICOM series.
  std::filesystem::create_directories(dir.file("empty_dir"));
  expect_error(dir.file("empty_dir"), StatusCode::kInvalidInput, "no DICOM series");
}

TEST(ReadLabelImage, TruncatedGzipIsAnError) {
  TempDir dir;
  const std::string good = dir.file("good.nii.gz");
  std::vector<std::uint16_t> values(20 * 20 * 20);
  std::mt19937 rng(7);
  for (auto& v : values) v = static_cast<std::uint16_t>(rng() % 50);
  write_itk_image<std::uint16_t>(good, {20, 20, 20}, values);
  ASSERT_TRUE(read_label_image(good).ok());
  const auto bytes = testing::read_bytes(good);
  const std::string cut = dir.file("cut.nii.gz");
  testing::write_bytes(cut, std::string(bytes.begin(), bytes.begin() + bytes.size() / 2));
  auto img = read_label_image(cut);
  ASSERT_FALSE(img.ok()) << "truncated file accepted";
  EXPECT_EQ(img.status().message().rfind(cut + ": ", 0), 0u) << img.status().message();
  EXPECT_EQ(img.status().message().find('\n'), std::string::npos);
  // Corrupt the compressed stream in the middle instead.
  std::string flipped(bytes.begin(), bytes.end());
  for (std::size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64; ++i) flipped[i] ^= 0x5a;
  const std::string bad = dir.file("corrupt.nii.gz");
  testing::write_bytes(bad, flipped);
  EXPECT_FALSE(read_label_image(bad).ok());
}

TEST(ReadLabelImage, TruncatedUncompressedFilesAreErrors) {
  TempDir dir;
  std::vector<std::uint16_t> values(20 * 20 * 20, 3);
  for (const std::string ext : {".nii", ".nrrd", ".mha"}) {
    SCOPED_TRACE(ext);
    const std::string good = dir.file("good" + ext);
    write_itk_image<std::uint16_t>(good, {20, 20, 20}, values, {}, false);
    ASSERT_TRUE(read_label_image(good).ok());
    const auto bytes = testing::read_bytes(good);
    const std::string cut = dir.file("cut" + ext);
    testing::write_bytes(cut, std::string(bytes.begin(), bytes.end() - 5000));
    auto img = read_label_image(cut);
    ASSERT_FALSE(img.ok()) << "truncated " << ext << " accepted";
    EXPECT_EQ(img.status().message().rfind(cut + ": ", 0), 0u) << img.status().message();
  }
  for (const std::string ext : {".nrrd", ".mha"}) {  // compressed voxel data, cut
    SCOPED_TRACE(ext + " compressed");
    std::vector<std::uint16_t> noisy(20 * 20 * 20);
    std::mt19937 rng(3);
    for (auto& v : noisy) v = static_cast<std::uint16_t>(rng() % 9);
    const std::string good = dir.file("goodz" + ext);
    write_itk_image<std::uint16_t>(good, {20, 20, 20}, noisy, {}, true);
    const auto bytes = testing::read_bytes(good);
    const std::string cut = dir.file("cutz" + ext);
    testing::write_bytes(cut, std::string(bytes.begin(), bytes.end() - bytes.size() / 3));
    EXPECT_FALSE(read_label_image(cut).ok()) << "truncated compressed " << ext << " accepted";
  }
  {  // .mhd whose .raw lost its tail
    const std::string mhd = dir.file("pair.mhd");
    write_itk_image<std::uint16_t>(mhd, {20, 20, 20}, values, {}, false);
    const auto raw = testing::read_bytes(dir.file("pair.raw"));
    testing::write_bytes(dir.file("pair.raw"), std::string(raw.begin(), raw.begin() + 100));
    EXPECT_FALSE(read_label_image(mhd).ok()) << "truncated .raw accepted";
  }
}

TEST(ReadLabelImage, BadValuesAreRefusedWithTheirVoxel) {
  TempDir dir;
  {
    std::vector<float> v(60, 1.f);
    v[1 + 5 * 2] = 2.5f;  // voxel (1, 2, 0)
    const std::string path = dir.file("frac.nii.gz");
    write_itk_image<float>(path, kDims, v);
    expect_error(path, StatusCode::kInvalidInput, "non-integral value 2.5 at voxel (1, 2, 0)");
  }
  {
    std::vector<std::int16_t> v(60, 2);
    v[59] = -3;
    const std::string path = dir.file("neg.nrrd");
    write_itk_image<std::int16_t>(path, kDims, v);
    expect_error(path, StatusCode::kInvalidInput, "negative label -3 at voxel (4, 3, 2)");
  }
  {
    std::vector<float> v(60, 1.f);
    v[3] = -1.f;
    const std::string path = dir.file("negf.mha");
    write_itk_image<float>(path, kDims, v);
    expect_error(path, StatusCode::kInvalidInput, "negative label");
  }
  {
    std::vector<std::uint32_t> v(60, 1);
    v[10] = 2147483648u;
    const std::string path = dir.file("big.nrrd");
    write_itk_image<std::uint32_t>(path, kDims, v);
    expect_error(path, StatusCode::kInvalidInput, "exceeds 2^31-1");
  }
  {
    const std::string path = dir.file("zero.nii.gz");
    write_itk_image<std::uint8_t>(path, kDims, std::vector<std::uint8_t>(60, 0));
    expect_error(path, StatusCode::kInvalidInput, "no labelled voxel");
  }
}

TEST(ReadLabelImage, BadShapesAreRefused) {
  TempDir dir;
  testing::register_itk_writers();
  {
    using Image2 = itk::Image<std::uint8_t, 2>;
    auto image = Image2::New();
    Image2::SizeType size = {{6, 7}};
    image->SetRegions(Image2::RegionType(size));
    image->Allocate();
    image->FillBuffer(1);
    auto writer = itk::ImageFileWriter<Image2>::New();
    const std::string path = dir.file("flat.nii.gz");
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
    expect_error(path, StatusCode::kInvalidInput, "2D image");
  }
  {  // 3D with a single slice
    const std::string path = dir.file("slice.nrrd");
    write_itk_image<std::uint8_t>(path, {6, 7, 1}, std::vector<std::uint8_t>(42, 1));
    expect_error(path, StatusCode::kInvalidInput, "2D image");
  }
  {
    using Image4 = itk::Image<std::uint8_t, 4>;
    auto image = Image4::New();
    Image4::SizeType size = {{3, 3, 3, 2}};
    image->SetRegions(Image4::RegionType(size));
    image->Allocate();
    image->FillBuffer(1);
    auto writer = itk::ImageFileWriter<Image4>::New();
    const std::string path = dir.file("time.nii.gz");
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
    expect_error(path, StatusCode::kInvalidInput, "with 2 volumes");
  }
  {
    using RGB = itk::RGBPixel<std::uint8_t>;
    using ImageRGB = itk::Image<RGB, 3>;
    auto image = ImageRGB::New();
    ImageRGB::SizeType size = {{3, 3, 3}};
    image->SetRegions(ImageRGB::RegionType(size));
    image->Allocate();
    RGB px;
    px.Set(1, 2, 3);
    image->FillBuffer(px);
    auto writer = itk::ImageFileWriter<ImageRGB>::New();
    const std::string path = dir.file("rgb.mha");
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
    expect_error(path, StatusCode::kInvalidInput, "3-component pixels");
  }
}

// Writes `values` (uint16, x fastest) as a DICOM series, one file per slice.
void write_dicom_series(const std::string& folder, const std::array<std::size_t, 3>& dims,
                        const std::vector<std::uint16_t>& values, const Frame& frame) {
  testing::register_itk_writers();
  using Image = itk::Image<std::uint16_t, 3>;
  using Slice = itk::Image<std::uint16_t, 2>;
  auto image = Image::New();
  Image::SizeType size;
  for (int d = 0; d < 3; ++d) size[d] = dims[d];
  image->SetRegions(Image::RegionType(size));
  Image::SpacingType sp;
  Image::PointType org;
  for (int d = 0; d < 3; ++d) {
    sp[d] = frame.spacing[d];
    org[d] = frame.origin[d];
  }
  image->SetSpacing(sp);
  image->SetOrigin(org);
  image->Allocate();
  std::copy(values.begin(), values.end(), image->GetBufferPointer());

  auto gdcm = itk::GDCMImageIO::New();
  gdcm->KeepOriginalUIDOn();
  using Dict = itk::MetaDataDictionary;
  std::vector<Dict*> dicts;
  std::vector<Dict> storage(dims[2]);
  std::vector<std::string> names;
  for (std::size_t k = 0; k < dims[2]; ++k) {
    Dict& d = storage[k];
    auto set = [&d](const char* tag, const std::string& v) { itk::EncapsulateMetaData(d, tag, v); };
    // MR Image Storage: GDCM ignores the image plane (position, spacing) of Secondary Capture.
    set("0008|0060", "MR");
    set("0008|0016", "1.2.840.10008.5.1.4.1.1.4");
    set("0020|000d", "1.2.826.0.1.3680043.2.1125.1.111");
    set("0020|000e", "1.2.826.0.1.3680043.2.1125.1.222");
    set("0020|0013", std::to_string(k + 1));
    std::ostringstream pos;
    pos.precision(10);
    pos << frame.origin[0] << "\\" << frame.origin[1] << "\\"
        << frame.origin[2] + static_cast<double>(k) * frame.spacing[2];
    set("0020|0032", pos.str());
    set("0020|0037", "1\\0\\0\\0\\1\\0");
    std::ostringstream ps;
    ps << frame.spacing[1] << "\\" << frame.spacing[0];  // DICOM: row spacing, column spacing
    set("0028|0030", ps.str());
    set("0018|0050", std::to_string(frame.spacing[2]));
    dicts.push_back(&d);
    names.push_back(folder + "/slice" + std::to_string(100 + k) + ".dcm");
  }
  auto writer = itk::ImageSeriesWriter<Image, Slice>::New();
  writer->SetInput(image);
  writer->SetImageIO(gdcm);
  writer->SetFileNames(names);
  writer->SetMetaDataDictionaryArray(&dicts);
  writer->Update();
}

TEST(ReadLabelImage, DicomSeriesDirectory) {
  TempDir dir;
  const std::array<std::size_t, 3> dims{8, 7, 5};
  std::vector<std::uint16_t> values(8 * 7 * 5);
  for (std::size_t i = 0; i < values.size(); ++i)
    values[i] = static_cast<std::uint16_t>((i % 11 == 0) ? 0 : 1 + (i / 37) * 300);
  Frame frame;
  frame.spacing = {0.8, 0.9, 2.5};
  frame.origin = {-10, 20, 30};
  write_dicom_series(dir.path().string(), dims, values, frame);
  auto img = read_label_image(dir.path().string());
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->pixel_type, "uint16");
  EXPECT_EQ(img->volume.dims, (std::array<std::int64_t, 3>{8, 7, 5}));
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(img->volume.spacing[d], frame.spacing[d], 1e-4) << d;
    EXPECT_NEAR(img->volume.origin[d], frame.origin[d], 1e-4) << d;
  }
  EXPECT_EQ(img->volume.labels, std::vector<Label>(values.begin(), values.end()));
}

TEST(ReadLabelImage, RealLiver) {
  const std::string path = std::string(LABELMESH_TEST_DATA_DIR) + "/cgal_liver.nii.gz";
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  const auto& v = img->volume;
  EXPECT_EQ(v.dims, (std::array<std::int64_t, 3>{438, 353, 165}));
  EXPECT_NEAR(v.spacing[0], 0.617, 1e-3);
  EXPECT_NEAR(v.spacing[1], 0.617, 1e-3);
  EXPECT_NEAR(v.spacing[2], 1.333, 1e-3);
  std::map<Label, std::size_t> counts;
  for (Label l : v.labels) ++counts[l];
  std::set<Label> labels;
  for (const auto& [l, c] : counts) labels.insert(l);
  EXPECT_EQ(labels, (std::set<Label>{0, 84, 85, 127, 255}));
  EXPECT_EQ(counts[84], 2u);  // per tests/data/README.md
}

TEST(ReadLabelImage, RealTotalSegmentatorAndNoBackground) {
  {
    const std::string path =
        std::string(LABELMESH_TEST_DATA_DIR) + "/totalseg_example_seg_mr.nii.gz";
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img->volume.dims, (std::array<std::int64_t, 3>{117, 91, 20}));
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(img->volume.spacing[d], 3.0, 1e-3);
    std::set<Label> labels(img->volume.labels.begin(), img->volume.labels.end());
    labels.erase(0);
    EXPECT_EQ(labels.size(), 23u);
    EXPECT_LE(*labels.rbegin(), 49);
  }
  {
    const std::string path = std::string(LABELMESH_TEST_DATA_DIR) + "/itk_KmeansT1PrelimSeg.nii.gz";
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img->volume.dims, (std::array<std::int64_t, 3>{128, 128, 62}));
    // Almost no background: 126 zero voxels of about a million (tests/data/README.md says none).
    std::map<Label, std::size_t> counts;
    for (Label l : img->volume.labels) ++counts[l];
    EXPECT_EQ(counts.size(), 7u);
    for (Label l = 1; l <= 6; ++l) EXPECT_GT(counts[l], 1000u) << l;
    EXPECT_LT(counts[0], 1000u);
  }
  {
    const std::string path = std::string(LABELMESH_TEST_DATA_DIR) + "/cgal_12323.nii.gz";
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img->volume.dims, (std::array<std::int64_t, 3>{2, 2, 2}));
    EXPECT_NEAR(img->volume.spacing[0], 100.0, 1e-6);
    std::set<Label> labels(img->volume.labels.begin(), img->volume.labels.end());
    EXPECT_EQ(labels, (std::set<Label>{0, 1, 2, 3}));
  }
}

}  // namespace
}  // namespace labelmesh::io

namespace labelmesh::io {
namespace {

TEST(ReadLabelImage, EveryRealFileMatchesTheDataReadme) {
  struct Expect {
    const char* file;
    std::array<std::int64_t, 3> dims;
    double spacing0;
    std::size_t min_labels;  // non-zero labels present
  };
  const Expect files[] = {
      {"cgal_420.nii.gz", {2, 2, 2}, 100.0, 2},
      {"totalseg_example_seg_fast_force_split.nii.gz", {122, 101, 112}, 3.0, 61},
      {"niivue_torsoLabel.nii.gz", {384, 320, 89}, 0.782, 11},
      {"ndi_bigbrain_subcortical.nii.gz", {310, 374, 317}, 0.5, 22},
  };
  for (const auto& e : files) {
    SCOPED_TRACE(e.file);
    auto img = read_label_image(std::string(LABELMESH_TEST_DATA_DIR) + "/" + e.file);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img->volume.dims, e.dims);
    EXPECT_NEAR(img->volume.spacing[0], e.spacing0, 1e-3);
    EXPECT_NEAR(std::abs(img->volume.direction_determinant()), 1.0, 1e-4);
    std::set<Label> labels(img->volume.labels.begin(), img->volume.labels.end());
    labels.erase(0);
    EXPECT_EQ(labels.size(), e.min_labels);
  }
}

}  // namespace
}  // namespace labelmesh::io

namespace labelmesh::io {
namespace {

TEST(ReadLabelImage, FileWithoutReadPermission) {
  TempDir dir;
  const std::string path = dir.file("locked.nii.gz");
  write_itk_image<std::uint8_t>(path, kDims, std::vector<std::uint8_t>(60, 1));
  std::filesystem::permissions(path, std::filesystem::perms::none);
  if (std::ifstream(path).good()) GTEST_SKIP() << "running as root: permissions are not enforced";
  auto img = read_label_image(path);
  ASSERT_FALSE(img.ok());
  EXPECT_EQ(img.status().code(), StatusCode::kIoError);
  EXPECT_EQ(img.status().message(), path + ": cannot open for reading");
}

}  // namespace
}  // namespace labelmesh::io
