// Helpers shared by the mesh readers (internal to io/): whole-file reading, a whitespace token
// reader with line numbers for error messages, and checks of the assembled mesh.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "labelmesh/core/status.h"
#include "labelmesh/io/read_mesh.h"

namespace labelmesh::io::detail {

// The file's bytes; IoError "<path>: cannot read: <reason>".
StatusOr<std::string> read_whole_file(const std::string& path);

// Whitespace-separated tokens of a text, with the line of each.
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  // Next token, or empty at the end. Skips comment lines starting with `comment` if non-zero.
  std::string_view next(char comment = 0);
  std::string_view peek(char comment = 0);
  bool at_end(char comment = 0) { return peek(comment).empty(); }
  std::int64_t line() const { return line_; }
  // Rest of the current line (for names in quotes), without the line break.
  std::string_view rest_of_line();
  // Parsers: false when the token is not a number of that kind.
  static bool to_int(std::string_view s, std::int64_t& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
  }
  static bool to_double(std::string_view s, double& out);

 private:
  void skip(char comment);
  std::string_view text_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1;
};

// Checks ids and labels of an assembled mesh: InvalidInput "<path>: ..." on the first problem.
Status check_mesh(const std::string& path, const MeshFile& m);

}  // namespace labelmesh::io::detail
