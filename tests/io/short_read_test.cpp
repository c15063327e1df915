// Every reader path obtains exactly the voxels its header announces: a header promising more
// voxels than the file holds is an error naming the file (never zeros), for NIfTI (.nii, .nii.gz),
// NRRD (raw, gzip, detached .nhdr) and MetaImage (.mha raw and compressed, .mhd raw). A MetaImage
// whose CompressedDataSize undercounts its stream is read in full, with a warning.
#include <gtest/gtest.h>
#include <itkImageFileReader.h>
#include <zlib.h>

#include <cstring>

#include <random>
#include <regex>

#include "io/read_test_util.h"
#include "labelmesh/io/read_label_image.h"

namespace labelmesh::io {
namespace {

using testing::TempDir;

constexpr std::array<std::size_t, 3> kDims{20, 20, 20};

// Labels on every slice, up to the last one (the slices ITK would zero).
std::vector<std::uint16_t> noisy_labels() {
  std::vector<std::uint16_t> v(kDims[0] * kDims[1] * kDims[2]);
  std::mt19937 rng(11);
  for (auto& x : v) x = static_cast<std::uint16_t>(1 + rng() % 6);
  return v;
}

std::string text(const std::vector<char>& b) { return std::string(b.begin(), b.end()); }

// Replaces the first match of `re` in the header part of `bytes` (before `header_end`).
std::string edit_header(std::string bytes, const std::string& re, const std::string& with) {
  std::smatch m;
  const std::string head = bytes.substr(0, std::min<std::size_t>(bytes.size(), 1024));
  EXPECT_TRUE(std::regex_search(head, m, std::regex(re))) << re;
  if (m.empty()) return bytes;
  return bytes.replace(static_cast<std::size_t>(m.position(0)), static_cast<std::size_t>(m.length(0)), with);
}

void expect_short_read_error(const std::string& path) {
  auto img = read_label_image(path);
  ASSERT_FALSE(img.ok()) << path << " read although it holds fewer voxels than announced";
  EXPECT_EQ(img.status().code(), StatusCode::kIoError) << img.status().message();
  EXPECT_EQ(img.status().message().rfind(path + ": ", 0), 0u) << img.status().message();
  EXPECT_EQ(img.status().message().find('\n'), std::string::npos);
}

TEST(ShortRead, MetaImageCompressedDataSizeSmallerThanTheStream) {
  TempDir dir;
  const auto values = noisy_labels();
  const std::string good = dir.file("good.mha");
  testing::write_itk_image<std::uint16_t>(good, kDims, values, {}, true);
  const std::string bytes = text(testing::read_bytes(good));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(bytes, m, std::regex(R"(CompressedDataSize = (\d+))")));
  const long size = std::stol(m[1].str());
  // As found in the wild: the key says a third of the real compressed length.
  const std::string undercount = dir.file("undercount.mha");
  testing::write_bytes(undercount, edit_header(bytes, R"(CompressedDataSize = \d+)",
                                               "CompressedDataSize = " + std::to_string(size / 3)));
  {  // The fixture reproduces the bug: ITK alone loses the end of the image (zeros in a Release
     // build; whatever the allocator left there under ASan).
    testing::register_itk_writers();
    auto reader = itk::ImageFileReader<itk::Image<std::uint16_t, 3>>::New();
    reader->SetFileName(undercount);
    reader->Update();
    const std::uint16_t* p = reader->GetOutput()->GetBufferPointer();
    std::size_t wrong = 0;
    for (std::size_t n = values.size() - kDims[0] * kDims[1]; n < values.size(); ++n) wrong += p[n] != values[n];
    EXPECT_GT(wrong, 0u) << "ITK now reads the whole stream: the fixture tests nothing";
  }
  auto img = read_label_image(undercount);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->volume.labels, std::vector<Label>(values.begin(), values.end()));
  ASSERT_EQ(img->warnings.size(), 1u);
  EXPECT_EQ(img->warnings[0].rfind(undercount + ": CompressedDataSize", 0), 0u) << img->warnings[0];
  EXPECT_FALSE(img->nifti.present);

  // The key undercounts and the stream itself is cut: no full image anywhere, an error.
  const std::string cut = dir.file("undercount_cut.mha");
  std::string cut_bytes = text(testing::read_bytes(undercount));
  cut_bytes.resize(cut_bytes.size() - static_cast<std::size_t>(size) / 2);
  testing::write_bytes(cut, cut_bytes);
  expect_short_read_error(cut);

  // A correct key: read by ITK as before, without warning.
  auto plain = read_label_image(good);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_TRUE(plain->warnings.empty());
  EXPECT_EQ(plain->volume.labels, std::vector<Label>(values.begin(), values.end()));
}

TEST(ShortRead, MetaImageBigEndianUndercountIsSwapped) {
  TempDir dir;
  const auto values = noisy_labels();
  const std::string good = dir.file("good.mha");
  testing::write_itk_image<std::uint16_t>(good, kDims, values, {}, true);
  std::string bytes = text(testing::read_bytes(good));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(bytes, m, std::regex(R"(CompressedDataSize = (\d+))")));
  const long size = std::stol(m[1].str());
  bytes = edit_header(bytes, R"(CompressedDataSize = \d+)", "CompressedDataSize = " + std::to_string(size / 2));
  // The stream stays little-endian; saying MSB must then swap: values become v * 256.
  bytes = edit_header(bytes, R"(BinaryDataByteOrderMSB = False)", "BinaryDataByteOrderMSB = True ");
  const std::string path = dir.file("msb.mha");
  testing::write_bytes(path, bytes);
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  ASSERT_EQ(img->volume.labels.size(), values.size());
  for (std::size_t n = 0; n < values.size(); n += 97) EXPECT_EQ(img->volume.labels[n], values[n] * 256);
}

TEST(ShortRead, HeadersPromisingMoreVoxelsThanStored) {
  TempDir dir;
  const auto values = noisy_labels();
  struct Case {
    std::string name;
    bool compress;
    std::string re, with;
  };
  const std::vector<Case> cases = {
      {"raw.mha", false, R"(DimSize = 20 20 20)", "DimSize = 20 20 21"},
      {"zlib.mha", true, R"(DimSize = 20 20 20)", "DimSize = 20 20 21"},
      {"raw.nrrd", false, R"(sizes: 20 20 20)", "sizes: 20 20 21"},
      {"gzip.nrrd", true, R"(sizes: 20 20 20)", "sizes: 20 20 21"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string good = dir.file("good_" + c.name);
    testing::write_itk_image<std::uint16_t>(good, kDims, values, {}, c.compress);
    const std::string bad = dir.file(c.name);
    testing::write_bytes(bad, edit_header(text(testing::read_bytes(good)), c.re, c.with));
    expect_short_read_error(bad);
  }
  {  // NIfTI, plain and gzipped: dim[3] raised from 20 to 21 in the binary header.
    for (const std::string ext : {".nii", ".nii.gz"}) {
      SCOPED_TRACE(ext);
      const std::string good = dir.file("good" + ext);
      testing::write_itk_image<std::uint16_t>(good, kDims, values, {}, ext == ".nii.gz");
      gzFile in = gzopen(good.c_str(), "rb");
      std::string bytes;
      char buf[65536];
      for (int n; (n = gzread(in, buf, sizeof buf)) > 0;) bytes.append(buf, static_cast<std::size_t>(n));
      gzclose(in);
      ASSERT_GE(bytes.size(), 352u);
      const std::int16_t dim3 = 21;
      std::memcpy(bytes.data() + 46, &dim3, 2);
      const std::string bad = dir.file("bad" + ext);
      if (ext == ".nii.gz") {
        gzFile out = gzopen(bad.c_str(), "wb");
        gzwrite(out, bytes.data(), static_cast<unsigned>(bytes.size()));
        gzclose(out);
      } else {
        testing::write_bytes(bad, bytes);
      }
      expect_short_read_error(bad);
    }
  }
  {  // Detached headers: .nhdr with a short .raw, .mhd with a short .raw.
    for (const std::string ext : {".nhdr", ".mhd"}) {
      SCOPED_TRACE(ext);
      TempDir sub;
      const std::string header = sub.file("pair" + ext);
      testing::write_itk_image<std::uint16_t>(header, kDims, values, {}, false);
      std::string data_file;
      for (const auto& e : std::filesystem::directory_iterator(sub.path()))
        if (e.path().extension() != ext) data_file = e.path().string();
      ASSERT_FALSE(data_file.empty());
      const auto raw = testing::read_bytes(data_file);
      testing::write_bytes(data_file, std::string(raw.begin(), raw.end() - 2));  // one voxel short
      expect_short_read_error(header);
    }
  }
}

TEST(ShortRead, AbsurdHeaderSizeIsRefusedWithoutAllocating) {
  TempDir dir;
  const std::string path = dir.file("huge.mha");
  testing::write_bytes(path,
                       "ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\n"
                       "ElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n"
                       "xxxx");
  expect_short_read_error(path);
}

}  // namespace
}  // namespace labelmesh::io
