// Reading a 3D label image (segmentation) from disk into a LabelVolume, through ITK.
#pragma once

#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io {

// A label image as read from a file, with what the file says about its labels.
struct LabelImage {
  LabelVolume volume;  // labels as int32; dims, spacing, origin, direction as ITK reports (LPS)
  LabelTable table;    // names/colours found in the file itself (.seg.nrrd segments), else empty
  // Component type as ITK reads it, e.g. "uint16", "int32", "float32". A NIfTI file with a
  // scl_slope/scl_inter scaling reads as "float32" (values scaled, then checked for integrality).
  std::string pixel_type;
};

struct ReadOptions {
  // A .seg.nrrd with several layers whose segments overlap is an error by default. When true, it
  // is flattened instead: where segments of different layers share a voxel, the segment of the
  // highest-numbered layer wins. Default false.
  bool flatten_layers = false;
};

// Reads the label image at `path`:
//  - a file ITK can read: NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd);
//  - a 3D Slicer segmentation (.seg.nrrd): segment names and colours go to `table`, and the layers
//    of a multi-layer segmentation are combined (see ReadOptions::flatten_layers);
//  - a directory: the first DICOM series found in it (GDCM), e.g. a label map stored as DICOM.
// Accepted pixels: one component of any integer type (8 to 64 bits, signed or unsigned) or
// float/double whose values are all integral; every value must lie in 0 .. 2^31-1. A 4D image with
// exactly one volume is squeezed to 3D.
// Errors (message "<path>: <problem>", one line): kIoError when the file is missing, unreadable,
// truncated or corrupt; kInvalidInput for a 2D image (or one voxel thick along an axis), a 4D
// image with several volumes, multi-component pixels, non-integral or out-of-range values,
// negative labels, an image without any labelled (non-zero) voxel, overlapping .seg.nrrd layers.
StatusOr<LabelImage> read_label_image(const std::string& path, const ReadOptions& options = {});

}  // namespace labelmesh::io
