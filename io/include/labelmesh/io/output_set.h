// Staged outputs: every file of a run is written to a temporary name in the output folder and
// all are renamed into place by commit(). Destroying an OutputSet without commit() removes the
// temporaries, so a failed run leaves no half-written file and never clobbers a good earlier
// output.
//
//   OutputSet out(dir);
//   LABELMESH_RETURN_IF_ERROR(out.prepare());
//   LABELMESH_RETURN_IF_ERROR(write_surface_vtp(out.stage("surface.vtp"), mesh, table));
//   LABELMESH_RETURN_IF_ERROR(out.commit());
#pragma once

#include <string>
#include <vector>

#include "labelmesh/core/status.h"

namespace labelmesh::io {

class OutputSet {
 public:
  // `dir` need not exist yet; prepare() creates it.
  explicit OutputSet(std::string dir);
  ~OutputSet();  // removes uncommitted temporaries (and folders stage() created, if empty)
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Creates the folder (and its parents) and checks that a file can be written in it. Removes
  // the temporaries a killed run left behind (ours by name, whose process id no longer runs) from
  // the folder and its direct sub-folders.
  // IoError "<dir>: cannot create folder: <reason>" or "<dir>: cannot write: <reason>".
  Status prepare();

  // Returns the temporary path to write instead of dir/relative_name (a hidden name in the same
  // folder, so the final rename is atomic), creating sub-folders such as "labels/". Staging the
  // same name twice returns the same path.
  std::string stage(const std::string& relative_name);

  // Renames every staged file to its final name, replacing older files. Fails (renaming nothing)
  // with IoError "<final path>: staged file was not written" if a staged temporary is missing.
  Status commit();

  const std::string& dir() const { return dir_; }
  // dir/relative_name.
  std::string final_path(const std::string& relative_name) const;
  // Relative names staged so far and not yet committed, in staging order.
  std::vector<std::string> staged_names() const;

 private:
  struct Staged {
    std::string relative;
    std::string final_path;
    std::string temp_path;
  };
  std::string dir_;
  std::vector<Staged> staged_;
  std::vector<std::string> created_dirs_;  // by stage(), deepest last
};

}  // namespace labelmesh::io
