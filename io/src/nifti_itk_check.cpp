// The header check before ITK reads a NIfTI file, on the header as ITK will see it.
//
// ITK 5.2's NiftiImageIO aborts the whole process (vnl_svd's assert_finite) on a transform that
// holds a NaN or an infinity. The check must see the fields ITK will use, and nifti_io decides
// them leniently: the layout by the magic, the size field or dim[0], the byte order by dim[0],
// the first 348 bytes read as NIfTI-1 even where the size field announces NIfTI-2. Mirroring
// those rules by hand missed cases twice (fuzz_nifti: nifti-crash-2e9ae0b3199f,
// nifti-crash-49b220142aaa), so the header is read here by ITK's own bundled nifti_io
// (nifti_image_read without the voxels, the call NiftiImageIO::ReadImageInformation makes) and
// its matrices are checked. nifti1_io.h is installed with ITK's headers and ITKniftiio is one of
// its exported targets; it stays private to this file.
#include <nifti1_io.h>

#include <memory>

#include "nifti_header.h"

namespace labelmesh::io::detail {

Status check_nifti_as_itk_reads(const std::string& path) {
  const std::unique_ptr<nifti_image, void (*)(nifti_image*)> nim(nifti_image_read(path.c_str(), 0),
                                                                 nifti_image_free);
  if (!nim) return Status::Ok();  // ITK will not read it either, and says why
  NiftiHeader h;
  h.dim[0] = nim->ndim;
  for (int d = 1; d < 8; ++d) {
    h.dim[d] = nim->dim[d];
    h.pixdim[d] = nim->pixdim[d];
  }
  h.qform_code = nim->qform_code;
  h.sform_code = nim->sform_code;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      h.qform[r * 4 + c] = nim->qto_xyz.m[r][c];
      h.sform[r * 4 + c] = nim->sto_xyz.m[r][c];
    }
  // check_nifti_finite checks every matrix entry; the quaternion's own fields end up in them.
  return check_nifti_finite(path, h);
}

}  // namespace labelmesh::io::detail
