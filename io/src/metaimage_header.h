// Internal: a MetaImage (.mha/.mhd) header read the way ITK's MetaIO reads it, and the checks
// that run before ITK sees the file (see metaimage_header.cpp).
#pragma once

#include <istream>
#include <string>
#include <utility>
#include <vector>

#include "labelmesh/core/status.h"

namespace labelmesh::io::detail {

// One "key = value" record: the key as MetaIO matches it, the value text from its first
// character (after the separator and any white space, which may span lines) to the end of
// that line.
struct MetaField {
  std::string key;
  std::string value;
};

// The header records up to and including ElementDataFile (where MetaIO stops and the voxels of
// a LOCAL file begin: `data_offset`, -1 when not reached). Mirrors MetaIO's MET_Read tokenizer:
// '=' or ':' separates key and value, leading white space is skipped, a key ends at the
// separator or a newline and loses trailing blanks, a key of 500 characters ends the header.
// A value line of 500 characters or more makes MetaIO's stream fail, and a key of 255 or more
// overflows its field name: both reported in `overlong`.
struct MetaHeader {
  std::vector<MetaField> fields;
  long long data_offset = -1;
  bool overlong = false;
};
MetaHeader scan_metaimage_header(std::istream& in);

// MetaImage voxel data, checked against the header before ITK reads it.
struct MetaImageData {
  bool replace = false;               // use `voxels` instead of ITK's Read()
  std::vector<unsigned char> voxels;  // inflated, in the machine's byte order
  std::vector<std::string> warnings;
};
// An empty result for files that are no MetaImage (by suffix).
StatusOr<MetaImageData> check_metaimage(const std::string& path);

}  // namespace labelmesh::io::detail
