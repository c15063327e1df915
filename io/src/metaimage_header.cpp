// MetaImage headers, read as ITK's MetaIO reads them, and checked before ITK sees the file.
//
// MetaIO (ITK 5.2, Modules/ThirdParty/MetaIO, metaUtils.cxx MET_Read) tokenizes a header so:
// white space before a key is skipped; a key runs to '=' or ':' or the end of the line (at most
// 500 characters, else reading stops) and loses trailing blanks; the value starts after the
// next '=' or ':' (searched across lines) and any blanks; each value is read to the end of its
// line with getline(s, 500), which fails the stream on a line of 500 characters or more. ElementDataFile ends the
// header. scan_metaimage_header repeats exactly this, so that the checks below see the keys
// MetaIO will act on (a line-based "key = value" reading missed "NDims : 1e70", which kept
// MetaIO reading for minutes; found by fuzz_metaimage).

#include "metaimage_header.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace labelmesh::io::detail {
namespace {

namespace fs = std::filesystem;

// Inflates `data` (zlib or gzip stream, as MetaIO writes) into at most `limit` bytes.
// Returns the number of bytes obtained.
std::uint64_t inflate_bytes(const unsigned char* data, std::size_t size, std::uint64_t limit,
                            std::vector<unsigned char>* out) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) return 0;  // 15 + 32: zlib or gzip header
  std::vector<unsigned char> chunk(1 << 16);
  std::uint64_t total = 0;
  std::size_t consumed = 0;
  int rc = Z_OK;
  while (rc == Z_OK && total < limit) {
    if (zs.avail_in == 0) {
      const std::size_t step = std::min<std::size_t>(size - consumed, 1u << 30);
      if (step == 0) break;
      zs.next_in = const_cast<unsigned char*>(data + consumed);
      zs.avail_in = static_cast<uInt>(step);
      consumed += step;
    }
    const std::uint64_t want = std::min<std::uint64_t>(chunk.size(), limit - total);
    zs.next_out = chunk.data();
    zs.avail_out = static_cast<uInt>(want);
    rc = inflate(&zs, Z_NO_FLUSH);
    const std::uint64_t got = want - zs.avail_out;
    if (out) out->insert(out->end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got));
    total += got;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0 && consumed < size) rc = Z_OK;  // feed more input
  }
  inflateEnd(&zs);
  return total;
}

}  // namespace

MetaHeader scan_metaimage_header(std::istream& in) {
  MetaHeader header;
  const auto blank = [](int c) { return c == ' ' || c == '\t'; };
  const auto separator = [](int c) { return c == '=' || c == ':'; };
  for (;;) {
    int c = in.get();
    while (c != EOF && !separator(c) && std::isspace(c)) c = in.get();
    std::string key;
    while (c != EOF && !separator(c) && c != '\r' && c != '\n' && key.size() < 500) {
      key.push_back(static_cast<char>(c));
      c = in.get();
    }
    if (c == EOF || key.size() >= 500) break;
    // MetaIO copies an unknown key into a 255-byte field name with strcpy (metaTypes.h
    // MET_FieldRecordType::name): a longer one overflows it (found by fuzz_metaimage).
    if (key.size() >= 255) header.overlong = true;
    while (key.size() > 1 && blank(static_cast<unsigned char>(key.back()))) key.pop_back();
    key.resize(std::strlen(key.c_str()));  // MetaIO compares keys with strcmp: a NUL ends one
    // MET_SkipToVal: to the next separator (this one, or one on a later line), past blanks.
    while (c != EOF && !separator(c)) c = in.get();
    while (c != EOF && (separator(c) || blank(c))) c = in.get();
    // At the end of the file MetaIO still marks the key defined, with an empty value (an
    // "ElementDataFile = " at the very end made it open the header's folder as data).
    std::string value;
    for (; c != EOF && c != '\n' && value.size() < 500; c = in.get()) value.push_back(static_cast<char>(c));
    if (value.size() >= 500) {  // refused (see overlong); no need to read a binary blob to its end
      header.overlong = true;
      break;
    }
    value.resize(std::strlen(value.c_str()));  // what MetaIO's C strings and >> see
    // MetaIO strips trailing white space and unprintable characters from string values.
    while (!value.empty() && (!std::isprint(static_cast<unsigned char>(value.back())) ||
                              std::isspace(static_cast<unsigned char>(value.back()))))
      value.pop_back();
    const bool last = key == "ElementDataFile";
    header.fields.push_back({std::move(key), std::move(value)});
    if (last) {
      header.data_offset = c == EOF ? -1 : static_cast<long long>(in.tellg());
      break;
    }
    if (c == EOF) break;
  }
  return header;
}

// MetaImage voxel data, checked against the header (ITK's MetaImage reader zero-fills what is
// missing without a word):
//  - uncompressed: the data length (.mha: after the header; .mhd: the ElementDataFile) must cover
//    DimSize x ElementNumberOfChannels x the ElementType size;
//  - compressed: the whole stream is inflated here. It must yield the full image. ITK inflates
//    only CompressedDataSize bytes; when that key is smaller than the stream and the first
//    CompressedDataSize bytes do not hold the image, the voxels inflated here replace ITK's read
//    (with a warning). zlib's inflate does the work; only the header keys are parsed by hand.

StatusOr<MetaImageData> check_metaimage(const std::string& path) {
  MetaImageData result;
  auto ends_with = [&](const std::string& suffix) {
    return path.size() >= suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (!ends_with(".mha") && !ends_with(".mhd")) return result;
  std::ifstream f(path, std::ios::binary);
  const MetaHeader header = scan_metaimage_header(f);
  std::map<std::string, std::string> keys;  // the last value of each key, as MetaIO keeps it
  for (const MetaField& field : header.fields) {
    if (field.key == "NDims") {
      // MetaIO reads every array field with NDims entries (as (size_t)(int)NDims): a huge or
      // negative NDims keeps it reading for minutes (found by fuzz_metaimage). A label image has
      // 2 to 4 axes; allow 1 to 16. Checked at each occurrence, as MetaIO uses each in turn.
      std::istringstream is(field.value);
      double nd = 0;
      is >> nd;
      if (!is || !std::isfinite(nd) || nd != std::floor(nd) || nd < 1 || nd > 16)
        return InvalidInput(path + ": NDims '" + field.value.substr(0, 40) +
                            "' is not a number of axes from 1 to 16");
    }
    keys[field.key] = field.value;
  }
  if (header.overlong)
    return InvalidInput(path + ": a MetaImage header key is longer than 254 characters or a value longer than 499, "
                               "more than MetaIO reads");
  if (keys.count("ElementDataFile")) {
    // ITK's MetaIO opens an empty name as the header's folder (and then asks for 2^63 bytes);
    // a control character (a NUL cuts the name short) is no file name either. Found by fuzzing.
    const std::string& name = keys["ElementDataFile"];
    if (name.empty())
      return InvalidInput(path + ": ElementDataFile is empty (it must be LOCAL or name the data file)");
    if (std::any_of(name.begin(), name.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
      return InvalidInput(path + ": ElementDataFile holds a control character, so it names no file");
    // A file pattern ("slice%03d.raw 1 40 1") or "LIST": MetaIO splits it into words of at most
    // 79 characters (MET_StringToWordArray, new char[80]) and overflows that buffer on a longer
    // one (found by fuzz_metaimage).
    const bool pattern = name.find('%') != std::string::npos, list = !pattern && name.rfind("LIST", 0) == 0;
    if (pattern || list) {
      std::vector<std::string> words;
      {
        std::istringstream in(name);
        for (std::string w; in >> w;) words.push_back(w);
      }
      for (const std::string& w : words)
        if (w.size() >= 80)
          return InvalidInput(path + ": ElementDataFile pattern has a word longer than the 79 characters MetaIO reads");
      // MetaIO then prints file names with the pattern (sprintf) and steps from the first to
      // the last index by the step; a step of 0 divided by zero (found by fuzz_metaimage) and
      // any other conversion than one integer one would read memory that is not there. So:
      // "NAME%0Nd.EXT FIRST LAST [STEP]" with 0 <= FIRST <= LAST, STEP >= 1, at most 100000
      // files; or "LIST" or "LIST ND" with 1 <= N <= NDims.
      const auto integer = [](const std::string& w, long long& v) {
        if (w.empty() || w.size() > 9 || !std::all_of(w.begin(), w.end(), [](char c) { return c >= '0' && c <= '9'; }))
          return false;
        v = std::stoll(w);
        return true;
      };
      if (pattern) {
        const std::string& f = words.empty() ? name : words[0];
        const auto at = f.find('%');
        std::size_t k = at + 1;
        while (k < f.size() && f[k] >= '0' && f[k] <= '9') ++k;
        long long first = 0, last = 0, step = 1;
        const bool ok_format = words.size() >= 3 && words.size() <= 4 && f.find('%', at + 1) == std::string::npos &&
                               k < f.size() && f[k] == 'd' && k - at <= 3;
        const bool ok_range = ok_format && integer(words[1], first) && integer(words[2], last) &&
                              (words.size() < 4 || integer(words[3], step)) && step >= 1 && first <= last &&
                              (last - first) / step < 100000;
        if (!ok_range)
          return InvalidInput(path + ": ElementDataFile '" + name.substr(0, 60) +
                              "' is not a file pattern labelmesh reads (NAME%0Nd.EXT FIRST LAST [STEP], one integer field)");
      } else {
        long long nd = 0, dims = 0;
        const bool ok = words[0] == "LIST" &&
                        (words.size() == 1 ||
                         (words.size() == 2 && words[1].size() >= 2 && (words[1].back() == 'D' || words[1].back() == 'd') &&
                          integer(words[1].substr(0, words[1].size() - 1), nd) && keys.count("NDims") &&
                          integer(keys["NDims"], dims) && nd >= 1 && nd <= dims));
        if (!ok)
          return InvalidInput(path + ": ElementDataFile '" + name.substr(0, 60) + "' is not LIST or LIST ND (N up to NDims)");
      }
    }
  }
  if (!keys.count("ElementDataFile") || !keys.count("DimSize") || !keys.count("ElementType"))
    return result;  // let ITK report it
  auto is_true = [&](const char* key) {
    const std::string v = keys.count(key) ? keys[key] : "";
    return v == "True" || v == "true" || v == "TRUE" || v == "1";
  };
  const bool is_compressed = is_true("CompressedData");
  if (keys.count("HeaderSize")) return result;
  static const std::map<std::string, std::uint64_t> kSize = {
      {"MET_CHAR", 1},      {"MET_UCHAR", 1},      {"MET_SHORT", 2}, {"MET_USHORT", 2},
      {"MET_INT", 4},       {"MET_UINT", 4},       {"MET_LONG", 4},  {"MET_ULONG", 4},
      {"MET_LONG_LONG", 8}, {"MET_ULONG_LONG", 8}, {"MET_FLOAT", 4}, {"MET_DOUBLE", 8}};
  auto it = kSize.find(keys["ElementType"]);
  if (it == kSize.end()) return result;
  const std::uint64_t element = it->second;
  std::uint64_t expected = element;  // uncompressed voxel bytes
  {
    std::istringstream is(keys["DimSize"]);
    for (std::uint64_t d; is >> d;) {
      if (d != 0 && expected > std::numeric_limits<std::uint64_t>::max() / d)
        return IoError(path + ": DimSize '" + keys["DimSize"] + "' is too large");
      expected *= d;
    }
  }
  std::uint64_t declared = 0;  // CompressedDataSize, 0 if absent
  try {
    if (keys.count("ElementNumberOfChannels"))
      expected *= std::max<std::uint64_t>(1, std::stoull(keys["ElementNumberOfChannels"]));
    if (is_compressed && keys.count("CompressedDataSize"))
      declared = std::stoull(keys["CompressedDataSize"]);
  } catch (const std::exception&) {
    return result;  // malformed numbers: let ITK report them
  }
  const std::string data_file = keys["ElementDataFile"];
  std::error_code ec;
  std::string data_path = path;
  std::uint64_t offset = 0;
  // MetaIO's order: LOCAL (any of its three spellings), a LIST, a file pattern (a '%'), else one
  // file name, spaces and all. The named files must exist and hold the voxels before a buffer is
  // allocated for them: a header naming a missing file ("LOCset = 1 2 3", found by
  // fuzz_metaimage) with a huge DimSize made read_label_image ask for 64 GiB first.
  const auto data_at = [&](const std::string& name) { return fs::path(path).parent_path() / name; };
  const auto regular = [&](const fs::path& data) -> Status {
    if (!fs::exists(data, ec)) return IoError(path + ": data file '" + data.string() + "' is missing");
    if (!fs::is_regular_file(data, ec))
      return IoError(path + ": data file '" + data.string() + "' is not a regular file");
    return Status::Ok();
  };
  if (data_file == "LOCAL" || data_file == "Local" || data_file == "local") {
    if (header.data_offset < 0) return result;
    offset = static_cast<std::uint64_t>(header.data_offset);
  } else if (data_file.rfind("LIST", 0) == 0 || data_file.find('%') != std::string::npos) {
    // The files, in order: a pattern's (its format checked above: one %0Nd field, N < 100, words
    // under 80 characters), or a LIST's, one name per line after the header, as many as the
    // axes beyond the files' own ("LIST ND": N axes per file, NDims - 1 without it) hold.
    std::vector<fs::path> files;
    std::vector<std::uint64_t> dims;
    {
      std::istringstream is(keys["DimSize"]);
      for (std::uint64_t d; is >> d;) dims.push_back(d);
    }
    if (dims.empty()) return result;  // let ITK report it
    std::istringstream in(data_file);
    std::string word;
    in >> word;
    if (word == "LIST") {
      std::size_t per_file = dims.size() - 1;
      if (in >> word) per_file = std::stoul(word);  // "ND", 1 <= N <= NDims (checked above)
      std::uint64_t count = 1;  // saturating: the names run out long before
      for (std::size_t d = per_file; d < dims.size(); ++d)
        count = dims[d] != 0 && count > std::numeric_limits<std::uint64_t>::max() / dims[d]
                    ? std::numeric_limits<std::uint64_t>::max()
                    : count * dims[d];
      if (header.data_offset < 0)
        return IoError(path + ": ElementDataFile LIST is not followed by the files' names");
      // As MetaIO reads them: the next lines, trailing blanks and unprintables cut, a last line
      // without its newline not read.
      std::ifstream names(path, std::ios::binary);
      names.seekg(static_cast<std::streamoff>(header.data_offset));
      for (std::string line; files.size() < count && std::getline(names, line) && !names.eof();) {
        while (!line.empty() && (std::isspace(static_cast<unsigned char>(line.back())) ||
                                 !std::isprint(static_cast<unsigned char>(line.back()))))
          line.pop_back();
        files.push_back(data_at(line));
      }
      if (files.size() < count)
        return IoError(path + ": ElementDataFile LIST names " + std::to_string(files.size()) + " files where DimSize needs " +
                       std::to_string(count));
    } else {
      // FIRST LAST [STEP], at most as many files as the last axis has slices (MetaIO's cap).
      long long first = 0, last = 0, step = 1;
      in >> first >> last;
      if (!(in >> step)) step = 1;
      for (long long i = first; i <= last && files.size() < dims.back(); i += step) {
        char name[256];
        std::snprintf(name, sizeof name, word.c_str(), static_cast<int>(i));
        files.push_back(data_at(name));
      }
    }
    std::uint64_t total = 0;
    for (const fs::path& data : files) {
      LABELMESH_RETURN_IF_ERROR(regular(data));
      total += static_cast<std::uint64_t>(fs::file_size(data, ec));
    }
    // Deflate's largest ratio is 1032:1.
    if (is_compressed ? static_cast<double>(expected) > 1032.0 * static_cast<double>(total) + 65536.0
                      : total < expected)
      return IoError(path + ": the files its ElementDataFile names hold " + std::to_string(total) +
                     " bytes, too few for " + std::to_string(expected) + " bytes of voxels");
    return result;
  } else {
    const fs::path data = data_at(data_file);
    if (!fs::exists(data, ec)) {
      // MetaIO then tries NAME.gz and NAME.Z, read as compressed: bounded by deflate's ratio.
      for (const char* ext : {".gz", ".Z"}) {
        const fs::path packed = data_at(data_file + ext);
        if (!fs::is_regular_file(packed, ec)) continue;
        if (static_cast<double>(expected) > 1032.0 * static_cast<double>(fs::file_size(packed, ec)) + 65536.0)
          return IoError(path + ": data file '" + packed.string() + "' is too small for " +
                         std::to_string(expected) + " bytes of voxels");
        return result;
      }
    }
    LABELMESH_RETURN_IF_ERROR(regular(data));
    data_path = data.string();
  }
  const auto file_size = static_cast<std::uint64_t>(fs::file_size(data_path, ec));
  if (ec) return result;
  const std::uint64_t available = file_size > offset ? file_size - offset : 0;
  if (!is_compressed) {
    if (available < expected)
      return IoError(path + ": truncated MetaImage voxel data (" + std::to_string(available) +
                     " bytes of " + std::to_string(expected) + " expected)");
    return result;
  }
  if (declared > available)
    return IoError(path + ": truncated MetaImage voxel data (" + std::to_string(available) +
                   " compressed bytes of " + std::to_string(declared) +
                   " expected by CompressedDataSize)");
  std::vector<unsigned char> compressed(static_cast<std::size_t>(available));
  {
    std::ifstream d(data_path, std::ios::binary);
    d.seekg(static_cast<std::streamoff>(offset));
    d.read(reinterpret_cast<char*>(compressed.data()), static_cast<std::streamsize>(available));
    if (static_cast<std::uint64_t>(d.gcount()) != available)
      return IoError(path + ": cannot read the compressed voxel data");
  }
  // What ITK would obtain: the first CompressedDataSize bytes (or all, without that key).
  const std::size_t itk_bytes = declared > 0 ? static_cast<std::size_t>(declared) : compressed.size();
  if (inflate_bytes(compressed.data(), itk_bytes, expected, nullptr) >= expected) return result;
  std::vector<unsigned char> voxels;
  const std::uint64_t full = inflate_bytes(compressed.data(), compressed.size(), expected, &voxels);
  if (full < expected)
    return IoError(path + ": truncated or corrupt compressed MetaImage voxel data (" +
                   std::to_string(full) + " bytes of " + std::to_string(expected) +
                   " expected after decompression)");
  // Only reached when CompressedDataSize undercounts the stream.
  result.warnings.push_back(path + ": CompressedDataSize " + std::to_string(declared) +
                            " is smaller than the compressed voxel data (" +
                            std::to_string(available) + " bytes); read the whole stream (" +
                            std::to_string(expected) + " voxel bytes), as ITK would have left " +
                            "the voxels past CompressedDataSize at 0");
  if ((is_true("BinaryDataByteOrderMSB") || is_true("ElementByteOrderMSB")) != (std::endian::native == std::endian::big) &&
      element > 1) {
    for (std::size_t i = 0; i + element <= voxels.size(); i += element)
      std::reverse(voxels.begin() + static_cast<std::ptrdiff_t>(i),
                   voxels.begin() + static_cast<std::ptrdiff_t>(i + element));
  }
  result.replace = true;
  result.voxels = std::move(voxels);
  return result;
}

}  // namespace labelmesh::io::detail
