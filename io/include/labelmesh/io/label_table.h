// Reading label description tables: label id -> name and colour.
#pragma once

#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io {

// Reads a label table. The format is detected from the content:
//  - ITK-SNAP label description file: `IDX R G B A VIS MSH "LABEL"` (R, G, B in 0..255, A in
//    0..1, the name in double quotes). A file whose entries carry a quoted name is this format.
//  - 3D Slicer colour table (.ctbl / .txt) and FreeSurfer LUT (FreeSurferColorLUT.txt): lines
//    `index name R G B [A]` with R, G, B, A integers in 0..255; a name may have several words.
//  - 3D Slicer CSV colour table: header `LabelValue,Name,Color_R,Color_G,Color_B,Color_A,...`.
// Lines starting with '#' and blank lines are skipped. Colours are returned in [0, 1].
// Errors: kIoError when the file cannot be opened; kInvalidInput naming file and line
// ("<path>:<line>: <problem>") for a malformed line, an index outside 0..2^31-1, a colour out of
// range, a duplicated index, or a file without any entry.
StatusOr<LabelTable> read_label_table(const std::string& path);

}  // namespace labelmesh::io
