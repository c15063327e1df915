// Reading label images through ITK.
//
// 1. Open: a directory is read as a DICOM series (GDCMSeriesFileNames, first series UID,
//    ImageSeriesReader into double voxels, component type taken from the first slice); a file goes
//    through the ImageIO that ITK's factory picks (NIfTI, NRRD, MetaImage, GDCM). The IO factories
//    are registered once here, since the project does not use ITK_USE_FILE.
// 2. ReadImageInformation gives dimensions, components, component type and the physical frame
//    (spacing, origin, direction cosines: already LPS for every ITK IO). The voxel buffer is read
//    raw in the stored component type and converted to int32 with one template per type, checking
//    integrality (float/double), sign and range (0 .. 2^31-1) per voxel.
// 3. Shape checks: fewer than 3 dimensions or an axis of size 1 is a 2D image; trailing axes of
//    size 1 are squeezed (4D with one volume); more volumes or components are refused, except the
//    layers of a 3D Slicer .seg.nrrd (segment metadata present), combined in seg_nrrd.cpp.
// 4. An image without any non-zero voxel is refused. Every ITK exception is caught here and
//    becomes a one-line Status "<path>: <problem>".
#include "labelmesh/io/read_label_image.h"

#include <itkGDCMImageIO.h>
#include <itkGDCMImageIOFactory.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
#include <itkImageSeriesReader.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIO.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIO.h>
#include <itkNrrdImageIOFactory.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <type_traits>
#include <vector>

#include "metaimage_header.h"
#include "nifti_header.h"
#include "seg_nrrd.h"

namespace labelmesh::io {
namespace {

namespace fs = std::filesystem;

void register_itk_factories() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Library code never prints: ITK warnings (e.g. "No Series were found") would go to stderr.
    // This is process-wide; every condition ITK warns about is reported through Status here.
    itk::Object::GlobalWarningDisplayOff();
    itk::NiftiImageIOFactory::RegisterOneFactory();
    itk::NrrdImageIOFactory::RegisterOneFactory();
    itk::MetaImageIOFactory::RegisterOneFactory();
    itk::GDCMImageIOFactory::RegisterOneFactory();
  });
}

// ITK messages span several lines and start with the source location; keep the description.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  std::string out;
  for (char c : s)
    if (!(c == ' ' && !out.empty() && out.back() == ' ')) out += c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  while (!out.empty() && out.front() == ' ') out.erase(0, 1);
  return out;
}

std::string component_name(itk::IOComponentEnum t) {
  using C = itk::IOComponentEnum;
  switch (t) {
    case C::UCHAR: return "uint8";
    case C::CHAR: return "int8";
    case C::USHORT: return "uint16";
    case C::SHORT: return "int16";
    case C::UINT: return sizeof(unsigned int) == 4 ? "uint32" : "uint64";
    case C::INT: return sizeof(int) == 4 ? "int32" : "int64";
    case C::ULONG: return sizeof(unsigned long) == 8 ? "uint64" : "uint32";
    case C::LONG: return sizeof(long) == 8 ? "int64" : "int32";
    case C::ULONGLONG: return "uint64";
    case C::LONGLONG: return "int64";
    case C::FLOAT: return "float32";
    case C::DOUBLE: return "float64";
    default: return "unknown";
  }
}

std::size_t component_size(itk::IOComponentEnum t) {
  using C = itk::IOComponentEnum;
  switch (t) {
    case C::UCHAR:
    case C::CHAR: return 1;
    case C::USHORT:
    case C::SHORT: return 2;
    case C::UINT:
    case C::INT: return sizeof(int);
    case C::ULONG:
    case C::LONG: return sizeof(long);
    case C::ULONGLONG:
    case C::LONGLONG: return sizeof(long long);
    case C::FLOAT: return sizeof(float);
    case C::DOUBLE: return sizeof(double);
    default: return 0;
  }
}

// An image as read, before shape checks: voxel values (one or more components) in the stored type.
struct RawImage {
  std::vector<std::size_t> dims;  // all axes ITK reports
  unsigned components = 1;
  itk::IOComponentEnum component_type = itk::IOComponentEnum::UNKNOWNCOMPONENTTYPE;
  std::vector<double> spacing, origin;
  std::vector<std::vector<double>> direction;  // direction[axis] = axis direction cosines
  std::vector<unsigned char> bytes;            // the voxel buffer, components interleaved
  std::map<std::string, std::string> dict;     // string-valued metadata (NRRD key/value pairs)
  NiftiTransformInfo nifti;                    // NIfTI files only
  std::vector<std::string> warnings;
};

std::string voxel_text(std::size_t voxel, const std::array<std::int64_t, 3>& dims) {
  const auto nx = static_cast<std::size_t>(dims[0]), ny = static_cast<std::size_t>(dims[1]);
  std::ostringstream os;
  os << "(" << voxel % nx << ", " << (voxel / nx) % ny << ", " << voxel / (nx * ny) << ")";
  return os.str();
}

// Converts `count` values of type T to labels, checking each. `components` values per voxel.
template <class T>
Status convert_values(const std::string& path, const unsigned char* bytes, std::size_t count,
                      unsigned components, const std::array<std::int64_t, 3>& dims,
                      std::vector<Label>& out) {
  out.resize(count);
  constexpr double kMax = static_cast<double>(std::numeric_limits<Label>::max());
  auto where = [&](std::size_t n) {
    std::string w = "voxel " + voxel_text(n / components, dims);
    if (components > 1) w += " layer " + std::to_string(n % components);
    return w;
  };
  for (std::size_t n = 0; n < count; ++n) {
    T v;
    std::memcpy(&v, bytes + n * sizeof(T), sizeof(T));
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v) || std::floor(v) != v) {
        std::ostringstream os;
        os.precision(17);
        os << path << ": non-integral value " << static_cast<double>(v) << " at " << where(n)
           << "; a label image needs integer values";
        return InvalidInput(os.str());
      }
      if (v < 0) {
        std::ostringstream os;
        os << path << ": negative label " << static_cast<double>(v) << " at " << where(n);
        return InvalidInput(os.str());
      }
      if (static_cast<double>(v) > kMax) {
        std::ostringstream os;
        os.precision(17);
        os << path << ": label " << static_cast<double>(v) << " at " << where(n)
           << " exceeds 2^31-1";
        return InvalidInput(os.str());
      }
    } else {
      if constexpr (std::is_signed_v<T>) {
        if (v < 0)
          return InvalidInput(path + ": negative label " + std::to_string(v) + " at " + where(n));
      }
      if constexpr (sizeof(T) >= sizeof(Label)) {
        if (static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(kMax))
          return InvalidInput(path + ": label " + std::to_string(v) + " at " + where(n) +
                              " exceeds 2^31-1");
      }
    }
    out[n] = static_cast<Label>(v);
  }
  return Status::Ok();
}

Status convert_any(const std::string& path, const RawImage& raw, std::size_t count,
                   const std::array<std::int64_t, 3>& dims, std::vector<Label>& out) {
  using C = itk::IOComponentEnum;
  const unsigned char* b = raw.bytes.data();
  const unsigned k = raw.components;
  switch (raw.component_type) {
    case C::UCHAR: return convert_values<unsigned char>(path, b, count, k, dims, out);
    case C::CHAR: return convert_values<signed char>(path, b, count, k, dims, out);
    case C::USHORT: return convert_values<unsigned short>(path, b, count, k, dims, out);
    case C::SHORT: return convert_values<short>(path, b, count, k, dims, out);
    case C::UINT: return convert_values<unsigned int>(path, b, count, k, dims, out);
    case C::INT: return convert_values<int>(path, b, count, k, dims, out);
    case C::ULONG: return convert_values<unsigned long>(path, b, count, k, dims, out);
    case C::LONG: return convert_values<long>(path, b, count, k, dims, out);
    case C::ULONGLONG: return convert_values<unsigned long long>(path, b, count, k, dims, out);
    case C::LONGLONG: return convert_values<long long>(path, b, count, k, dims, out);
    case C::FLOAT: return convert_values<float>(path, b, count, k, dims, out);
    case C::DOUBLE: return convert_values<double>(path, b, count, k, dims, out);
    default:
      return InvalidInput(path + ": unsupported pixel component type '" +
                          itk::ImageIOBase::GetComponentTypeAsString(raw.component_type) + "'");
  }
}

void copy_dictionary(const itk::MetaDataDictionary& dict, RawImage& raw) {
  for (const auto& key : dict.GetKeys()) {
    std::string value;
    if (itk::ExposeMetaData<std::string>(dict, key, value)) raw.dict[key] = value;
  }
}

// ITK's NIfTI reader accepts a truncated .nii or .nii.gz silently (the missing voxels read as
// zeros). So every gzip file is inflated once up front (the stream must reach its end with a
// matching CRC), and for single-file NIfTI (.nii, .nii.gz) the (inflated) length must cover
// vox_offset + the voxel data the header announces. Plain NRRD and MetaImage are not affected.
Status check_stream(const std::string& path, std::vector<unsigned char>& header) {
  bool gzip = false;
  {
    std::ifstream f(path, std::ios::binary);
    unsigned char magic[2] = {0, 0};
    f.read(reinterpret_cast<char*>(magic), 2);
    gzip = f && magic[0] == 0x1f && magic[1] == 0x8b;
  }
  auto ends_with = [&](const std::string& suffix) {
    return path.size() >= suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  const bool maybe_nifti = ends_with(".nii") || ends_with(".nii.gz") || ends_with(".hdr") ||
                           ends_with(".hdr.gz");
  if (!gzip && !maybe_nifti) return Status::Ok();

  gzFile gz = gzopen(path.c_str(), "rb");  // reads plain files transparently
  if (!gz) return IoError(path + ": cannot open for reading");
  std::vector<unsigned char> buffer(1 << 16);
  std::uint64_t total = 0;
  header.clear();
  int n = 0;
  while ((n = gzread(gz, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) {
    if (header.size() < 540)
      header.insert(header.end(), buffer.begin(),
                    buffer.begin() + std::min<std::size_t>(540 - header.size(), n));
    total += static_cast<std::uint64_t>(n);
  }
  int err = Z_OK;
  const char* what = gzerror(gz, &err);
  std::string problem;
  if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
    problem = std::string("corrupt or truncated gzip data (") + (what ? what : "zlib error") + ")";
  gzclose(gz);
  if (!problem.empty()) return IoError(path + ": " + problem);

  // NIfTI-1 (348-byte header, magic "n+1" at 344) or NIfTI-2 (540 bytes, magic "n+2" at 4).
  auto get = [&](std::size_t offset, auto value, bool swap) {
    unsigned char b[sizeof(value)];
    std::memcpy(b, header.data() + offset, sizeof(value));
    if (swap) std::reverse(b, b + sizeof(value));
    std::memcpy(&value, b, sizeof(value));
    return value;
  };
  std::uint64_t expected = 0;
  if (header.size() >= 348 && std::memcmp(header.data() + 344, "n+1", 4) == 0) {
    const bool swap = get(0, std::int32_t{0}, false) != 348;
    const auto ndim = get(40, std::int16_t{0}, swap);
    if (ndim < 1 || ndim > 7) return Status::Ok();  // let ITK report it
    std::uint64_t voxels = 1;
    for (int d = 1; d <= ndim; ++d)
      voxels *= static_cast<std::uint64_t>(
          std::max<std::int16_t>(1, get(40 + 2 * d, std::int16_t{0}, swap)));
    const auto bitpix = get(72, std::int16_t{0}, swap);
    const auto vox_offset = get(108, float{0}, swap);
    if (!(vox_offset >= 0 && vox_offset < 1e18f) || bitpix <= 0) return Status::Ok();  // ITK reports it
    expected =
        static_cast<std::uint64_t>(vox_offset) + voxels * static_cast<std::uint64_t>(bitpix) / 8;
  } else if (header.size() >= 540 && std::memcmp(header.data() + 4, "n+2", 3) == 0) {
    const bool swap = get(0, std::int32_t{0}, false) != 540;
    const auto ndim = get(16, std::int64_t{0}, swap);
    if (ndim < 1 || ndim > 7) return Status::Ok();
    std::uint64_t voxels = 1;
    for (int d = 1; d <= ndim; ++d)
      voxels *= static_cast<std::uint64_t>(
          std::max<std::int64_t>(1, get(16 + 8 * d, std::int64_t{0}, swap)));
    const auto bitpix = get(14, std::int16_t{0}, swap);
    const auto vox_offset = get(168, std::int64_t{0}, swap);
    if (vox_offset < 0 || bitpix <= 0) return Status::Ok();  // let ITK report it
    expected =
        static_cast<std::uint64_t>(vox_offset) + voxels * static_cast<std::uint64_t>(bitpix) / 8;
  } else {
    return Status::Ok();
  }
  if (total < expected)
    return IoError(path + ": truncated NIfTI file (" + std::to_string(total) + " bytes of " +
                   std::to_string(expected) + " expected" + (gzip ? " after decompression)" : ")"));
  return Status::Ok();
}

// .nhdr, .mhd and .hdr keep their voxels in another file; so may a .nrrd ("data file:" key) or a
// .mha (ElementDataFile other than LOCAL).
bool is_detached_header(const std::string& path) {
  for (const char* suffix : {".nhdr", ".mhd", ".hdr", ".hdr.gz"}) {
    const std::string s(suffix);
    if (path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0)
      return true;
  }
  std::ifstream f(path, std::ios::binary);
  std::string head(8192, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(f.gcount()));
  if (head.rfind("NRRD", 0) == 0) {
    head = head.substr(0, head.find("\n\n"));
    return head.find("\ndata file:") != std::string::npos ||
           head.find("\ndatafile:") != std::string::npos;
  }
  // A MetaImage header is text lines; a binary header (a NIfTI .nii holding these bytes by chance,
  // as a fuzzer input did) is not detached, so the size bound below still applies to it.
  const bool text = std::all_of(head.begin(), head.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(head.size(), 64)),
                                [](char c) { return c == '\n' || c == '\r' || c == '\t' || (c >= 32 && c < 127); });
  const auto key = head.find("ElementDataFile");
  if (text && key != std::string::npos) {
    const auto eol = head.find('\n', key);
    const std::string line = head.substr(key, eol == std::string::npos ? std::string::npos : eol - key);
    return line.find("LOCAL") == std::string::npos;
  }
  return false;
}

// The reader a file's suffix asks for, and the format's name; null for a suffix that names
// no format (ITK's factory then picks by content).
std::pair<itk::ImageIOBase::Pointer, std::string> io_for_suffix(const std::string& path) {
  std::string lower = fs::path(path).filename().string();
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  const auto ends = [&](const char* s) {
    const std::size_t n = std::strlen(s);
    return lower.size() >= n && lower.compare(lower.size() - n, n, s) == 0;
  };
  if (ends(".mha") || ends(".mhd")) return {itk::MetaImageIO::New().GetPointer(), "MetaImage"};
  if (ends(".nrrd") || ends(".nhdr")) return {itk::NrrdImageIO::New().GetPointer(), "NRRD"};
  for (const char* s : {".nii", ".nii.gz", ".hdr", ".hdr.gz", ".img", ".img.gz"})
    if (ends(s)) return {itk::NiftiImageIO::New().GetPointer(), "NIfTI"};
  if (ends(".dcm")) return {itk::GDCMImageIO::New().GetPointer(), "DICOM"};
  return {nullptr, ""};
}

// Reads a file with the ImageIO its suffix names, or else the one ITK's factory picks.
// Throws ITK exceptions.
StatusOr<RawImage> read_file(const std::string& path, const ReadOptions& options) {
  std::vector<unsigned char> header;
  LABELMESH_RETURN_IF_ERROR(check_stream(path, header));
  LABELMESH_ASSIGN_OR_RETURN(detail::MetaImageData meta, detail::check_metaimage(path));
  itk::ImageIOBase::Pointer io;
  if (auto [by_suffix, format] = io_for_suffix(path); by_suffix) {
    // The suffix names the format: ask that reader only. ITK's factory would fall back to any
    // reader that accepts the bytes, e.g. GDCM for a corrupt .mha with "DICM" at byte 128,
    // which then read it as DICOM and asked for gigabytes (found by fuzz_metaimage).
    if (!by_suffix->CanReadFile(path.c_str()))
      return InvalidInput(path + ": not a readable " + format + " file (corrupt or incomplete header)");
    io = by_suffix;
  } else {
    io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
  }
  if (!io)
    return InvalidInput(path +
                        ": not an image format we can read (NIfTI, NRRD, MetaImage, DICOM), "
                        "or a corrupt header");
  const bool nifti = std::string(io->GetNameOfClass()) == "NiftiImageIO";
  if (nifti) LABELMESH_RETURN_IF_ERROR(detail::check_nifti_as_itk_reads(path));
  io->SetFileName(path);
  io->ReadImageInformation();
  RawImage raw;
  raw.warnings = std::move(meta.warnings);
  const unsigned n = io->GetNumberOfDimensions();
  itk::ImageIORegion region(n);
  for (unsigned d = 0; d < n; ++d) {
    raw.dims.push_back(io->GetDimensions(d));
    raw.spacing.push_back(io->GetSpacing(d));
    raw.origin.push_back(io->GetOrigin(d));
    raw.direction.push_back(io->GetDirection(d));
    region.SetIndex(d, 0);
    region.SetSize(d, io->GetDimensions(d));
  }
  // NIfTI: the frame by our rule (nifti_header.cpp), not ITK's qform-first one.
  if (nifti && n >= 3) {
    if (auto h = detail::parse_nifti_header(header.data(), header.size())) {
      LABELMESH_ASSIGN_OR_RETURN(auto frame, detail::choose_nifti_frame(path, *h, options.nifti_transform,
                                                                        raw.nifti));
      if (frame) {
        for (unsigned d = 0; d < 3; ++d) {
          raw.spacing[d] = frame->spacing[d];
          raw.origin[d] = frame->origin[d];
          for (unsigned r = 0; r < 3; ++r) raw.direction[d][r] = frame->direction[r * 3 + d];
        }
      }
      if (raw.nifti.disagree) raw.warnings.push_back(detail::nifti_disagreement_warning(path, raw.nifti));
    }
  }
  raw.components = io->GetNumberOfComponents();
  raw.component_type = io->GetComponentType();
  copy_dictionary(io->GetMetaDataDictionary(), raw);
  // Refused before ITK reads the voxels, as to_label_image would refuse it after: ITK 5.2's
  // NiftiImageIO reads a multi-component image with a scale (scl_slope) as float components and
  // copies that many bytes out of the buffer of the stored ones (a heap overflow; found by
  // fuzz_nifti on an RGB24 header). Only a .seg.nrrd's layers may be components.
  if (raw.components > 1 && (nifti || !detail::has_segment_metadata(raw.dict)))
    return InvalidInput(path + ": " + std::to_string(raw.components) +
                        "-component pixels; a label image needs one component per voxel");
  io->SetIORegion(region);
  const std::size_t bytes = io->GetImageSizeInBytes();
  // A single file cannot hold more voxel bytes than deflate's largest ratio (1032:1) allows;
  // refusing such headers up front avoids allocating what a corrupt header claims.
  if (!is_detached_header(path)) {
    std::error_code ec;
    const auto size = static_cast<std::uint64_t>(fs::file_size(path, ec));
    if (!ec && static_cast<double>(bytes) > 1032.0 * static_cast<double>(size) + 65536.0)
      return IoError(path + ": header announces " + std::to_string(bytes) +
                     " bytes of voxel data, more than a file of " + std::to_string(size) +
                     " bytes can hold (corrupt header or truncated file)");
  }
  if (meta.replace) {
    if (meta.voxels.size() != bytes)
      return IoError(path + ": MetaImage voxel data of " + std::to_string(meta.voxels.size()) +
                     " bytes where ITK expects " + std::to_string(bytes));
    raw.bytes = std::move(meta.voxels);
  } else {
    raw.bytes.resize(bytes);
    io->Read(raw.bytes.data());
  }
  return raw;
}

// Reads the first DICOM series of a directory. Throws ITK exceptions.
StatusOr<RawImage> read_dicom_series(const std::string& path) {
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(path);
  const auto& uids = names->GetSeriesUIDs();
  if (uids.empty()) return InvalidInput(path + ": directory holds no DICOM series");
  const std::vector<std::string> files = names->GetFileNames(uids.front());
  if (files.empty()) return InvalidInput(path + ": DICOM series without files");

  auto first = itk::GDCMImageIO::New();
  first->SetFileName(files.front());
  first->ReadImageInformation();
  RawImage raw;
  raw.components = first->GetNumberOfComponents();
  raw.component_type = first->GetComponentType();
  if (raw.components != 1)
    return InvalidInput(path + ": DICOM series with " + std::to_string(raw.components) +
                        "-component pixels; a label image needs one component");

  using Image = itk::Image<double, 3>;
  auto reader = itk::ImageSeriesReader<Image>::New();
  reader->SetImageIO(itk::GDCMImageIO::New());
  reader->SetFileNames(files);
  reader->Update();
  Image* image = reader->GetOutput();
  const auto size = image->GetLargestPossibleRegion().GetSize();
  for (unsigned d = 0; d < 3; ++d) {
    raw.dims.push_back(size[d]);
    raw.spacing.push_back(image->GetSpacing()[d]);
    raw.origin.push_back(image->GetOrigin()[d]);
    std::vector<double> axis(3);
    for (unsigned r = 0; r < 3; ++r) axis[r] = image->GetDirection()[r][d];
    raw.direction.push_back(axis);
  }
  // Values as double (exact for every integer up to 2^53); checked like a float64 image, but the
  // stored component type is reported.
  const std::size_t count = image->GetLargestPossibleRegion().GetNumberOfPixels();
  raw.bytes.resize(count * sizeof(double));
  std::memcpy(raw.bytes.data(), image->GetBufferPointer(), raw.bytes.size());
  return raw;
}

StatusOr<LabelImage> to_label_image(const std::string& path, RawImage raw, bool is_dicom,
                                    const ReadOptions& options) {
  LabelImage result;
  result.pixel_type = component_name(raw.component_type);
  result.nifti = raw.nifti;
  result.warnings = raw.warnings;
  // DICOM voxels were read as double (see read_dicom_series); convert them as such.
  if (is_dicom) raw.component_type = itk::IOComponentEnum::DOUBLE;

  const std::size_t ndim = raw.dims.size();
  std::string dims_text;
  for (std::size_t d = 0; d < ndim; ++d) dims_text += (d ? "x" : "") + std::to_string(raw.dims[d]);
  if (ndim < 3)
    return InvalidInput(path + ": " + std::to_string(ndim) + "D image (" + dims_text +
                        "); a 3D label volume is required");

  const bool seg = detail::has_segment_metadata(raw.dict);
  std::size_t volumes = 1;  // product of the axes beyond the third
  for (std::size_t d = 3; d < ndim; ++d) volumes *= raw.dims[d];
  int layers = 1;
  bool layer_major = false;  // layers along axis 3 (value of voxel v, layer l at l * voxels + v)
  if (raw.components > 1) {
    if (!seg)
      return InvalidInput(path + ": " + std::to_string(raw.components) +
                          "-component pixels; a label image needs one component per voxel");
    layers = static_cast<int>(raw.components);
  }
  if (volumes > 1) {
    if (seg && raw.components == 1 && ndim == 4) {
      layers = static_cast<int>(volumes);
      layer_major = true;
    } else {
      return InvalidInput(path + ": " + std::to_string(ndim) + "D image (" + dims_text + ") with " +
                          std::to_string(volumes) +
                          " volumes; a single 3D label volume is required");
    }
  }
  LabelVolume& vol = result.volume;
  for (int d = 0; d < 3; ++d) {
    vol.dims[d] = static_cast<std::int64_t>(raw.dims[d]);
    if (raw.dims[d] < 2)
      return InvalidInput(path + ": 2D image (" + dims_text + ", one voxel thick along axis " +
                          std::to_string(d) + "); a 3D label volume is required");
    vol.spacing[d] = raw.spacing[d];
    vol.origin[d] = raw.origin[d];
    for (int r = 0; r < 3; ++r) vol.direction[r * 3 + d] = raw.direction[d][r];
  }

  const std::size_t voxels = vol.voxel_count();
  const std::size_t count = voxels * static_cast<std::size_t>(layers);
  std::vector<Label> values;
  {
    RawImage view;
    view.component_type = raw.component_type;
    view.components = layer_major ? 1u : static_cast<unsigned>(layers);
    view.bytes = std::move(raw.bytes);
    if (view.bytes.size() < count * component_size(view.component_type))
      return IoError(path + ": voxel data shorter than the header announces");
    std::array<std::int64_t, 3> where_dims = vol.dims;
    if (layer_major) where_dims[2] *= layers;  // error locations then count slices across layers
    LABELMESH_RETURN_IF_ERROR(convert_any(path, view, count, where_dims, values));
  }

  if (layers > 1) {
    if (layer_major) {
      std::vector<Label> interleaved(count);
      for (int l = 0; l < layers; ++l)
        for (std::size_t v = 0; v < voxels; ++v)
          interleaved[v * layers + l] = values[static_cast<std::size_t>(l) * voxels + v];
      values.swap(interleaved);
    }
    LABELMESH_ASSIGN_OR_RETURN(auto segments, detail::parse_segments(raw.dict, layers, path));
    LABELMESH_ASSIGN_OR_RETURN(result.table,
                               detail::combine_layers(path, values, voxels, layers, segments,
                                                      options.flatten_layers, vol.labels));
  } else {
    vol.labels = std::move(values);
    if (seg) {
      LABELMESH_ASSIGN_OR_RETURN(auto segments, detail::parse_segments(raw.dict, 1, path));
      result.table = detail::segment_table(segments);
    }
  }

  bool any = false;
  for (Label l : vol.labels)
    if (l != 0) {
      any = true;
      break;
    }
  if (!any) return InvalidInput(path + ": no labelled voxel (every value is 0)");
  return result;
}

}  // namespace

StatusOr<LabelImage> read_label_image(const std::string& path, const ReadOptions& options) {
  register_itk_factories();
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return IoError(path + ": no such file or directory");
  const bool is_dir = fs::is_directory(st);
  if (!is_dir) {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return IoError(path + ": cannot open for reading");
  }
  try {
    StatusOr<RawImage> raw = is_dir ? read_dicom_series(path) : read_file(path, options);
    if (!raw.ok()) return raw.status();
    return to_label_image(path, std::move(raw).value(), is_dir, options);
  } catch (const itk::ExceptionObject& e) {
    return IoError(path + ": " + one_line(e.GetDescription()));
  } catch (const std::exception& e) {
    return IoError(path + ": " + one_line(e.what()));
  }
}

}  // namespace labelmesh::io
