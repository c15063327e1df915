// A NIfTI-1 writer for tests, independent of ITK and of our reader: the 348-byte header written
// field by field (nifti1.h offsets), then 4 bytes of extension flag, then int16 voxels.
// Optionally gzipped (zlib's gzwrite), so .nii.gz fixtures can be made too.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace labelmesh::testing {

struct NiftiSpec {
  std::array<std::int16_t, 3> dims{10, 12, 14};
  std::array<float, 3> pixdim{2, 2, 2};
  float qfac = 1;  // pixdim[0]
  std::int16_t qform_code = 1, sform_code = 0;
  std::array<float, 3> quatern{0, 0, 0};  // b, c, d
  std::array<float, 3> qoffset{0, 0, 0};
  std::array<float, 12> srow{2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0};  // srow_x, srow_y, srow_z
};

// Writes `values` (x fastest) as int16 voxels with the header of `spec`.
inline void write_nifti1(const std::string& path, const NiftiSpec& spec,
                         const std::vector<std::int16_t>& values, bool gzip) {
  unsigned char h[352] = {};
  auto put = [&](int offset, auto v) { std::memcpy(h + offset, &v, sizeof v); };
  put(0, std::int32_t{348});
  put(40, std::int16_t{3});
  for (int d = 0; d < 3; ++d) put(42 + 2 * d, spec.dims[d]);
  for (int d = 3; d < 7; ++d) put(42 + 2 * d, std::int16_t{1});
  put(70, std::int16_t{4});   // datatype: DT_SIGNED_SHORT
  put(72, std::int16_t{16});  // bitpix
  put(76, spec.qfac);
  for (int d = 0; d < 3; ++d) put(80 + 4 * d, spec.pixdim[d]);
  put(108, 352.0f);  // vox_offset
  put(112, 1.0f);    // scl_slope
  put(123, std::uint8_t{10});  // xyzt_units: mm, s
  put(252, spec.qform_code);
  put(254, spec.sform_code);
  for (int i = 0; i < 3; ++i) put(256 + 4 * i, spec.quatern[i]);
  for (int i = 0; i < 3; ++i) put(268 + 4 * i, spec.qoffset[i]);
  for (int i = 0; i < 12; ++i) put(280 + 4 * i, spec.srow[i]);
  std::memcpy(h + 344, "n+1\0", 4);
  std::string bytes(reinterpret_cast<const char*>(h), sizeof h);
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(std::int16_t));
  if (gzip) {
    gzFile gz = gzopen(path.c_str(), "wb");
    gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size()));
    gzclose(gz);
  } else {
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
}

// The qform of `spec` as a row-major 3x4 RAS affine, by the NIfTI-1 standard's method 2
// (nifti1.h comments), written out independently of the reader's code.
inline std::array<double, 12> nifti_qform(const NiftiSpec& s) {
  const double b = s.quatern[0], c = s.quatern[1], d = s.quatern[2];
  const double a = std::sqrt(std::max(0.0, 1.0 - b * b - c * c - d * d));
  const double R[3][3] = {{a * a + b * b - c * c - d * d, 2 * b * c - 2 * a * d, 2 * b * d + 2 * a * c},
                          {2 * b * c + 2 * a * d, a * a + c * c - b * b - d * d, 2 * c * d - 2 * a * b},
                          {2 * b * d - 2 * a * c, 2 * c * d + 2 * a * b, a * a + d * d - c * c - b * b}};
  const double scale[3] = {s.pixdim[0], s.pixdim[1], s.pixdim[2] * (s.qfac < 0 ? -1.0 : 1.0)};
  std::array<double, 12> m{};
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) m[r * 4 + col] = R[r][col] * scale[col];
    m[r * 4 + 3] = s.qoffset[r];
  }
  return m;
}

inline std::array<double, 12> nifti_sform(const NiftiSpec& s) {
  std::array<double, 12> m{};
  for (int i = 0; i < 12; ++i) m[i] = s.srow[i];
  return m;
}

// Voxel (i, j, k) -> LPS mm under a RAS affine.
inline std::array<double, 3> nifti_lps(const std::array<double, 12>& m, double i, double j, double k) {
  std::array<double, 3> p{};
  for (int r = 0; r < 3; ++r) p[r] = m[r * 4] * i + m[r * 4 + 1] * j + m[r * 4 + 2] * k + m[r * 4 + 3];
  return {-p[0], -p[1], p[2]};
}

}  // namespace labelmesh::testing
