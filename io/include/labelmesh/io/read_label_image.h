// Reading a 3D label image (segmentation) from disk into a LabelVolume, through ITK.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io {

// Which NIfTI transform places the voxels (see ReadOptions::nifti_transform).
enum class NiftiTransform {
  kAuto,   // nibabel's and FSL's rule: sform if sform_code > 0, else qform if qform_code > 0,
           // else pixdim only
  kQform,  // the qform (quaternion); an error when qform_code is 0
  kSform,  // the sform (srow_x/y/z); an error when sform_code is 0
};

// What a NIfTI header says about its frame, and what was done with it.
struct NiftiTransformInfo {
  bool present = false;  // the input was a NIfTI file; the rest is meaningful only then
  int qform_code = 0, sform_code = 0;
  // Both 4x4 affines as stored (row-major, voxel index -> RAS mm), whatever their codes say.
  std::array<double, 16> qform{}, sform{};
  std::string used;  // "sform", "qform" or "pixdim"
  // Largest distance (mm) between where the qform and the sform put the image's 8 corner voxels;
  // 0 unless both codes are > 0.
  double disagreement_mm = 0;
  bool disagree = false;  // both codes > 0 and disagreement_mm above 1e-3 x the largest spacing
};

// A label image as read from a file, with what the file says about its labels.
struct LabelImage {
  LabelVolume volume;  // labels as int32; dims, spacing, origin, direction as ITK reports (LPS)
  LabelTable table;    // names/colours found in the file itself (.seg.nrrd segments), else empty
  // Component type as ITK reads it, e.g. "uint16", "int32", "float32". A NIfTI file with a
  // scl_slope/scl_inter scaling reads as "float32" (values scaled, then checked for integrality).
  std::string pixel_type;
  NiftiTransformInfo nifti;           // NIfTI inputs only
  // Conditions read through but worth telling the user, one line each, "<path>: <what>" (a
  // NIfTI qform/sform disagreement, a MetaImage CompressedDataSize shorter than its data).
  std::vector<std::string> warnings;
};

struct ReadOptions {
  // A .seg.nrrd with several layers whose segments overlap is an error by default. When true, it
  // is flattened instead: where segments of different layers share a voxel, the segment of the
  // highest-numbered layer wins. Default false.
  bool flatten_layers = false;
  // NIfTI only: which transform gives the voxels' physical positions. Default kAuto (sform
  // first, as nibabel, FSL and SPM do; ITK 5.2 alone would take the qform).
  NiftiTransform nifti_transform = NiftiTransform::kAuto;
};

// Reads the label image at `path`:
//  - a file ITK can read: NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd);
//  - a 3D Slicer segmentation (.seg.nrrd): segment names and colours go to `table`, and the layers
//    of a multi-layer segmentation are combined (see ReadOptions::flatten_layers);
//  - a directory: the first DICOM series found in it (GDCM), e.g. a label map stored as DICOM.
// Accepted pixels: one component of any integer type (8 to 64 bits, signed or unsigned) or
// float/double whose values are all integral; every value must lie in 0 .. 2^31-1. A 4D image with
// exactly one volume is squeezed to 3D.
// NIfTI frame: chosen by options.nifti_transform from the header, read by us (ITK 5.2 would take
// the qform); converted from NIfTI's RAS to LPS (x and y negated). When qform and sform are both
// set and disagree, `warnings` says so and `nifti` holds both matrices.
// Voxel count: every path checks that the file holds all the voxels its header announces; a short
// read is an error, never zeros. A compressed MetaImage whose CompressedDataSize is smaller than
// its compressed stream is read in full (with a warning) when the stream holds the whole image.
// Errors (message "<path>: <problem>", one line): kIoError when the file is missing, unreadable,
// truncated or corrupt; kInvalidInput for a 2D image (or one voxel thick along an axis), a 4D
// image with several volumes, multi-component pixels, non-integral or out-of-range values,
// negative labels, an image without any labelled (non-zero) voxel, overlapping .seg.nrrd layers,
// a forced NIfTI transform whose code is 0, a singular or sheared NIfTI affine.
StatusOr<LabelImage> read_label_image(const std::string& path, const ReadOptions& options = {});

}  // namespace labelmesh::io
