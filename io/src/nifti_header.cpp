// NIfTI frame: which of qform and sform places the voxels.
//
// A NIfTI header may carry two voxel->world transforms: the qform (a rotation as a quaternion,
// pixdim and a handedness flag qfac, code qform_code) and the sform (a general 3x4 affine in
// srow_x/y/z, code sform_code). ITK 5.2's NiftiImageIO prefers the qform; nibabel, FSL and SPM
// prefer the sform, so a file whose two transforms disagree (e.g. an MNI atlas whose qform was
// left behind) lands elsewhere in ITK than in every neuroimaging tool. We read the header
// ourselves (ITK does not expose the sform it ignored) and apply nibabel's rule
// (nibabel.nifti1.Nifti1Header.get_best_affine): sform when sform_code > 0, else qform when
// qform_code > 0, else pixdim only. The user can force either with ReadOptions::nifti_transform.
//
// The header layouts are the NIfTI-1 (nifti1.h, 348 bytes) and NIfTI-2 (nifti2.h, 540 bytes)
// standards, decoded here by hand (the dozen fields needed, NIfTI-2 included, which ITK 5.2's
// bundled NIfTI-1 nifti_io does not read). The check before ITK reads a file goes through that
// bundled nifti_io instead (nifti_itk_check.cpp), so that it sees the header exactly as ITK will.
// The quaternion -> matrix formula is nifti1_io.c's nifti_quatern_to_mat44. NIfTI is RAS; our
// volumes are LPS like ITK's: x and y rows of the affine are negated.
#include "nifti_header.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace labelmesh::io::detail {
namespace {

template <class T>
T get(const unsigned char* b, std::size_t offset, bool swap) {
  unsigned char tmp[sizeof(T)];
  std::memcpy(tmp, b + offset, sizeof(T));
  if (swap) std::reverse(tmp, tmp + sizeof(T));
  T v;
  std::memcpy(&v, tmp, sizeof(T));
  return v;
}

Affine quatern_to_affine(double b, double c, double d, double qx, double qy, double qz, double dx,
                         double dy, double dz, double qfac) {
  Affine m{};
  double a = 1.0 - (b * b + c * c + d * d);
  if (a < 1e-7) {  // special case of nifti1_io: 180 degree rotation, renormalise b, c, d
    a = 1.0 / std::sqrt(b * b + c * c + d * d);
    if (!std::isfinite(a)) a = 0;
    b *= a;
    c *= a;
    d *= a;
    a = 0.0;
  } else {
    a = std::sqrt(a);
  }
  const double xd = dx > 0 ? dx : 1.0, yd = dy > 0 ? dy : 1.0;
  double zd = dz > 0 ? dz : 1.0;
  if (qfac < 0) zd = -zd;
  const double r[3][3] = {{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
                          {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
                          {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}};
  const double s[3] = {xd, yd, zd};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i * 4 + j] = r[i][j] * s[j];
  m[3] = qx;
  m[7] = qy;
  m[11] = qz;
  m[15] = 1;
  return m;
}

std::array<double, 3> apply(const Affine& m, double i, double j, double k) {
  return {m[0] * i + m[1] * j + m[2] * k + m[3], m[4] * i + m[5] * j + m[6] * k + m[7],
          m[8] * i + m[9] * j + m[10] * k + m[11]};
}

std::string matrix_text(const Affine& m) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (int r = 0; r < 3; ++r) {
    os << (r ? "; " : "");
    for (int c = 0; c < 4; ++c) os << (c ? " " : "") << m[r * 4 + c];
  }
  os << "]";
  return os.str();
}

}  // namespace

std::optional<NiftiHeader> parse_nifti_header(const unsigned char* b, std::size_t size) {
  NiftiHeader h;
  // The byte order by the size field.
  bool swap = false;
  const auto byte_order = [&](std::int32_t hdr) {
    swap = get<std::int32_t>(b, 0, false) != hdr;
    return !swap || get<std::int32_t>(b, 0, true) == hdr;
  };
  double q[6];  // quatern_b, c, d, qoffset_x, y, z
  if (size >= 348 && (std::memcmp(b + 344, "n+1", 4) == 0 || std::memcmp(b + 344, "ni1", 4) == 0)) {
    if (!byte_order(348)) return std::nullopt;
    h.version = 1;
    for (int d = 0; d < 8; ++d) {
      h.dim[d] = get<std::int16_t>(b, 40 + 2 * d, swap);
      h.pixdim[d] = get<float>(b, 76 + 4 * d, swap);
    }
    h.bitpix = get<std::int16_t>(b, 72, swap);
    h.vox_offset = get<float>(b, 108, swap);
    h.qform_code = get<std::int16_t>(b, 252, swap);
    h.sform_code = get<std::int16_t>(b, 254, swap);
    for (int i = 0; i < 6; ++i) q[i] = get<float>(b, 256 + 4 * i, swap);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.sform[r * 4 + c] = get<float>(b, 280 + 16 * r + 4 * c, swap);
  } else if (size >= 540 && (std::memcmp(b + 4, "n+2", 3) == 0 || std::memcmp(b + 4, "ni2", 3) == 0)) {
    if (!byte_order(540)) return std::nullopt;
    h.version = 2;
    for (int d = 0; d < 8; ++d) {
      h.dim[d] = get<std::int64_t>(b, 16 + 8 * d, swap);
      h.pixdim[d] = get<double>(b, 104 + 8 * d, swap);
    }
    h.bitpix = get<std::int16_t>(b, 14, swap);
    h.vox_offset = static_cast<double>(get<std::int64_t>(b, 168, swap));
    h.qform_code = get<std::int32_t>(b, 344, swap);
    h.sform_code = get<std::int32_t>(b, 348, swap);
    for (int i = 0; i < 6; ++i) q[i] = get<double>(b, 352 + 8 * i, swap);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) h.sform[r * 4 + c] = get<double>(b, 400 + 32 * r + 8 * c, swap);
  } else {
    return std::nullopt;
  }
  h.qform_finite = std::all_of(q, q + 6, [](double v) { return std::isfinite(v); }) &&
                   std::all_of(h.pixdim.begin(), h.pixdim.begin() + 4,
                               [](double v) { return std::isfinite(v); });
  h.qform = quatern_to_affine(q[0], q[1], q[2], q[3], q[4], q[5], h.pixdim[1], h.pixdim[2],
                              h.pixdim[3], h.pixdim[0]);
  h.sform[15] = 1;
  h.sform_finite = std::all_of(h.sform.begin(), h.sform.end(), [](double v) { return std::isfinite(v); });
  return h;
}

Status check_nifti_finite(const std::string& path, const NiftiHeader& h) {
  // Beyond this a value is no physical size or position in mm, and ITK's single-precision
  // products of such values overflow to infinity.
  constexpr double kLargest = 1e18;
  const auto sane = [](double v) { return std::isfinite(v) && std::abs(v) <= kLargest; };
  const auto sane_affine = [&](const Affine& m) { return std::all_of(m.begin(), m.end(), sane); };
  const auto dims = std::clamp<std::int64_t>(h.dim[0], 0, 7);
  for (std::int64_t d = 1; d <= dims; ++d)
    if (!sane(h.pixdim[d]))
      return InvalidInput(path + ": NIfTI header: pixdim[" + std::to_string(d) +
                          "] (voxel size) is not a finite number of plausible size");
  if (h.qform_code > 0 && !(h.qform_finite && sane_affine(h.qform)))
    return InvalidInput(path + ": NIfTI header: the qform (qform_code " +
                        std::to_string(h.qform_code) +
                        ") holds a value that is not a finite number of plausible size (NaN, infinity or over 1e18)");
  if (h.sform_code > 0 && !(h.sform_finite && sane_affine(h.sform)))
    return InvalidInput(path + ": NIfTI header: the sform (sform_code " +
                        std::to_string(h.sform_code) +
                        ") holds a value that is not a finite number of plausible size (NaN, infinity or over 1e18)");
  return Status::Ok();
}

StatusOr<std::optional<NiftiFrame>> choose_nifti_frame(const std::string& path,
                                                       const NiftiHeader& h,
                                                       NiftiTransform choice,
                                                       NiftiTransformInfo& info) {
  info = NiftiTransformInfo{};
  info.present = true;
  info.qform_code = h.qform_code;
  info.sform_code = h.sform_code;
  info.qform = h.qform;
  info.sform = h.sform;
  const bool has_q = h.qform_code > 0, has_s = h.sform_code > 0;

  // Disagreement: the largest distance between the two mappings over the corner voxels.
  if (has_q && has_s) {
    double worst = 0, largest_spacing = 0;
    const double n[3] = {static_cast<double>(std::max<std::int64_t>(1, h.dim[1]) - 1),
                         static_cast<double>(std::max<std::int64_t>(1, h.dim[2]) - 1),
                         static_cast<double>(std::max<std::int64_t>(1, h.dim[3]) - 1)};
    for (int corner = 0; corner < 8; ++corner) {
      const double i = corner & 1 ? n[0] : 0, j = corner & 2 ? n[1] : 0, k = corner & 4 ? n[2] : 0;
      const auto p = apply(h.qform, i, j, k), q = apply(h.sform, i, j, k);
      worst = std::max(worst, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
    }
    for (int c = 0; c < 3; ++c)
      largest_spacing = std::max(
          largest_spacing, std::hypot(h.sform[c], h.sform[4 + c], h.sform[8 + c]));
    info.disagreement_mm = std::isfinite(worst) ? worst : 1e300;
    info.disagree = !(worst <= 1e-3 * std::max(largest_spacing, 1e-3));
  }

  const Affine* m = nullptr;
  switch (choice) {
    case NiftiTransform::kAuto:
      if (has_s) {
        m = &h.sform;
        info.used = "sform";
      } else if (has_q) {
        m = &h.qform;
        info.used = "qform";
      } else {
        info.used = "pixdim";
      }
      break;
    case NiftiTransform::kQform:
      if (!has_q)
        return InvalidInput(path + ": qform asked for (--nifti-transform qform) but qform_code is " +
                            std::to_string(h.qform_code) + " (no qform stored)");
      m = &h.qform;
      info.used = "qform";
      break;
    case NiftiTransform::kSform:
      if (!has_s)
        return InvalidInput(path + ": sform asked for (--nifti-transform sform) but sform_code is " +
                            std::to_string(h.sform_code) + " (no sform stored)");
      m = &h.sform;
      info.used = "sform";
      break;
  }
  if (m == nullptr) return std::optional<NiftiFrame>{};

  NiftiFrame f;
  std::array<std::array<double, 3>, 3> axis{};  // axis[c] = column c of the RAS 3x3 part
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) axis[c][r] = (*m)[r * 4 + c];
    f.spacing[c] = std::hypot(axis[c][0], axis[c][1], axis[c][2]);
    if (!(f.spacing[c] > 0) || !std::isfinite(f.spacing[c]))
      return InvalidInput(path + ": the NIfTI " + info.used + " " + matrix_text(*m) +
                          " is singular (axis " + std::to_string(c) + " has no length)");
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      const double cosine =
          (axis[a][0] * axis[b][0] + axis[a][1] * axis[b][1] + axis[a][2] * axis[b][2]) /
          (f.spacing[a] * f.spacing[b]);
      if (std::abs(cosine) > 1e-4)
        return InvalidInput(path + ": the NIfTI " + info.used + " " + matrix_text(*m) +
                            " is sheared (axes " + std::to_string(a) + " and " +
                            std::to_string(b) + " not orthogonal); a label volume needs " +
                            "orthogonal axes" +
                            (info.used == "sform" && has_q ? " (--nifti-transform qform reads "
                                                             "the qform instead)"
                                                           : ""));
    }
  // RAS -> LPS: negate the x and y rows.
  const double flip[3] = {-1, -1, 1};
  for (int r = 0; r < 3; ++r) {
    f.origin[r] = flip[r] * (*m)[r * 4 + 3];
    for (int c = 0; c < 3; ++c) f.direction[r * 3 + c] = flip[r] * axis[c][r] / f.spacing[c];
  }
  return std::optional<NiftiFrame>{f};
}

std::string nifti_disagreement_warning(const std::string& path, const NiftiTransformInfo& info) {
  std::ostringstream os;
  os.precision(4);
  os << path << ": NIfTI qform (code " << info.qform_code << ") and sform (code "
     << info.sform_code << ") disagree by up to " << std::fixed << info.disagreement_mm
     << " mm; using the " << info.used << " (qform " << std::defaultfloat
     << matrix_text(info.qform) << ", sform " << matrix_text(info.sform)
     << "; choose with --nifti-transform qform|sform)";
  return os.str();
}

}  // namespace labelmesh::io::detail
