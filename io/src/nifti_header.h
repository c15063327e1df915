// Internal: the NIfTI-1/NIfTI-2 header fields that fix a file's physical frame, and the rule that
// picks between its qform and sform (see nifti_header.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/io/read_label_image.h"

namespace labelmesh::io::detail {

// A 4x4 affine, row-major, mapping voxel indices (i, j, k, 1) to RAS millimetres (NIfTI's frame).
using Affine = std::array<double, 16>;

struct NiftiHeader {
  int version = 1;                  // 1 or 2
  std::array<std::int64_t, 8> dim{};  // dim[0] = number of dimensions
  std::array<double, 8> pixdim{};
  int bitpix = 0;
  double vox_offset = 0;
  int qform_code = 0, sform_code = 0;
  Affine qform{};  // from the quaternion, pixdim and qfac (nifti1_io's quatern_to_mat44)
  Affine sform{};  // srow_x, srow_y, srow_z
  bool qform_finite = true;  // quatern_b/c/d, qoffset_x/y/z, qfac and pixdim[1..3] all finite
  bool sform_finite = true;  // srow_x/y/z all finite
};

// Parses a NIfTI-1 ("n+1"/"ni1") or NIfTI-2 ("n+2"/"ni2") header of either byte order (by its
// size field) from its first `size` bytes. nullopt when the bytes are no NIfTI header (wrong size
// field or magic). Used for the frame; the check before ITK reads a file is
// check_nifti_as_itk_reads, on nifti_io's own reading of the header.
std::optional<NiftiHeader> parse_nifti_header(const unsigned char* bytes, std::size_t size);

// An error naming `path` when a transform the header declares (its code > 0), or the voxel sizes,
// hold a NaN, an infinity or a magnitude over 1e18. Checked before ITK reads the header: ITK 5.2's NiftiImageIO aborts
// the process (vnl_svd's assert_finite) on such a matrix; found by fuzz_nifti.
Status check_nifti_finite(const std::string& path, const NiftiHeader& h);

// check_nifti_finite on the header as ITK's bundled nifti_io reads it (the fields ITK will use,
// whatever layout, byte order and magic nifti_io settles on); Ok when nifti_io cannot read it.
// Called before ITK reads a NIfTI header (nifti_itk_check.cpp).
Status check_nifti_as_itk_reads(const std::string& path);

// The physical frame of the first three axes, in ITK's LPS frame.
struct NiftiFrame {
  std::array<double, 3> spacing{1, 1, 1};
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, columns = axes
};

// Chooses the transform of `h` (nibabel's and FSL's rule: sform when sform_code > 0, else qform
// when qform_code > 0, else pixdim only; or as `choice` forces) and fills `info` with both
// matrices, the choice and how far the two disagree. Returns the LPS frame, or nullopt to keep
// ITK's frame (neither code set: pixdim only, identity direction in LPS and origin 0, as ITK reads
// it; the standard attaches no orientation to this case).
// Errors name `path`: a forced transform whose code is 0, or a chosen affine that is singular or
// sheared (columns not orthogonal), which a LabelVolume cannot hold.
StatusOr<std::optional<NiftiFrame>> choose_nifti_frame(const std::string& path,
                                                       const NiftiHeader& h,
                                                       NiftiTransform choice,
                                                       NiftiTransformInfo& info);

// The one-line warning for a qform/sform disagreement: both codes, the distance, both matrices
// (RAS, as stored) and which one was used.
std::string nifti_disagreement_warning(const std::string& path, const NiftiTransformInfo& info);

}  // namespace labelmesh::io::detail
