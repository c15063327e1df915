// Gmsh MSH 4.1 ASCII writer for the tet mesh (format: gmsh.info/doc/texinfo, "MSH file format").
// The model is discrete: one volume entity per label (its physical group tag is the label), one
// surface entity per interface found in the tet mesh (physical tag T_k, see write_tets.h), each
// volume bounded by its interfaces (negative tag where the surface is oriented into it). All
// nodes go in one block on volume entity 1; element tags are tet index + 1 for the tets, then
// consecutive for the interface triangles.
#include <algorithm>
#include <array>
#include <limits>

#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

namespace {

struct Box {
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  Vec3 hi{std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
          std::numeric_limits<double>::lowest()};
  void add(const Vec3& p) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
};

void put_box(detail::FileWriter& w, const Box& b) {
  for (int i = 0; i < 3; ++i) {
    w.put(' ');
    w.put_double(b.lo[i]);
  }
  for (int i = 0; i < 3; ++i) {
    w.put(' ');
    w.put_double(b.hi[i]);
  }
}

void put_quoted(detail::FileWriter& w, std::string s) {
  std::replace(s.begin(), s.end(), '"', '\'');
  std::replace(s.begin(), s.end(), '\n', ' ');
  w.put('"');
  w.put(s);
  w.put('"');
}

}  // namespace

Status write_tets_msh(const std::string& path, const TetMesh& tets, const LabelTable& table) {
  LABELMESH_RETURN_IF_ERROR(detail::check_tets(path, tets));
  auto found = detail::find_tet_interfaces(tets);
  if (!found.ok()) return InvalidInput(path + ": " + found.status().message());
  const detail::TetInterfaces& ifs = *found;
  const detail::TetsByLabel groups = detail::group_tets_by_label(tets);
  const std::size_t nl = groups.labels.size();
  const std::size_t nk = ifs.size();

  std::vector<Box> vol_box(nl), surf_box(nk);
  for (std::size_t i = 0; i < nl; ++i) {
    for (auto j = groups.offsets[i]; j < groups.offsets[i + 1]; ++j) {
      for (std::int32_t v : tets.tets[static_cast<std::size_t>(groups.order[static_cast<std::size_t>(j)])]) {
        vol_box[i].add(tets.points[static_cast<std::size_t>(v)]);
      }
    }
  }
  for (std::size_t k = 0; k < nk; ++k) {
    for (auto j = ifs.offsets[k]; j < ifs.offsets[k + 1]; ++j) {
      for (std::int32_t v : ifs.faces[static_cast<std::size_t>(j)]) {
        surf_box[k].add(tets.points[static_cast<std::size_t>(v)]);
      }
    }
  }

  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n");
  w.put_int(static_cast<std::int64_t>(nl + nk));
  w.put('\n');
  for (Label l : groups.labels) {
    w.put("3 ");
    w.put_int(l);
    w.put(' ');
    put_quoted(w, detail::display_name(table, l));
    w.put('\n');
  }
  for (std::size_t k = 0; k < nk; ++k) {
    w.put("2 ");
    w.put_int(ifs.tag(k));
    w.put(' ');
    put_quoted(w, detail::display_name(table, ifs.pairs[k][0]) + "|" +
                      detail::display_name(table, ifs.pairs[k][1]));
    w.put('\n');
  }
  w.put("$EndPhysicalNames\n$Entities\n0 0 ");
  w.put_int(static_cast<std::int64_t>(nk));
  w.put(' ');
  w.put_int(static_cast<std::int64_t>(nl));
  w.put('\n');
  for (std::size_t k = 0; k < nk; ++k) {
    w.put_int(static_cast<std::int64_t>(k + 1));
    put_box(w, surf_box[k]);
    w.put(" 1 ");
    w.put_int(ifs.tag(k));
    w.put(" 0\n");
  }
  for (std::size_t i = 0; i < nl; ++i) {
    const Label l = groups.labels[i];
    std::vector<std::int64_t> bounds;
    for (std::size_t k = 0; k < nk; ++k) {
      if (ifs.pairs[k][0] == l) bounds.push_back(static_cast<std::int64_t>(k + 1));
      if (ifs.pairs[k][1] == l) bounds.push_back(-static_cast<std::int64_t>(k + 1));
    }
    w.put_int(static_cast<std::int64_t>(i + 1));
    put_box(w, vol_box[i]);
    w.put(" 1 ");
    w.put_int(l);
    w.put(' ');
    w.put_int(static_cast<std::int64_t>(bounds.size()));
    for (std::int64_t b : bounds) {
      w.put(' ');
      w.put_int(b);
    }
    w.put('\n');
  }
  w.put("$EndEntities\n$Nodes\n");
  const auto np = static_cast<std::int64_t>(tets.points.size());
  if (nl == 0 || np == 0) {
    w.put("0 0 0 0\n");
  } else {
    w.put("1 ");
    w.put_int(np);
    w.put(" 1 ");
    w.put_int(np);
    w.put("\n3 1 0 ");
    w.put_int(np);
    w.put('\n');
    for (std::int64_t v = 1; v <= np; ++v) {
      w.put_int(v);
      w.put('\n');
    }
    for (const Vec3& p : tets.points) {
      w.put_double(p[0]);
      w.put(' ');
      w.put_double(p[1]);
      w.put(' ');
      w.put_double(p[2]);
      w.put('\n');
    }
  }
  w.put("$EndNodes\n$Elements\n");
  const auto nt = static_cast<std::int64_t>(tets.tets.size());
  const auto nf = static_cast<std::int64_t>(ifs.faces.size());
  w.put_int(static_cast<std::int64_t>(nl + nk));
  w.put(' ');
  w.put_int(nt + nf);
  w.put(nt + nf > 0 ? " 1 " : " 0 ");
  w.put_int(nt + nf);
  w.put('\n');
  for (std::size_t i = 0; i < nl; ++i) {
    w.put("3 ");
    w.put_int(static_cast<std::int64_t>(i + 1));
    w.put(" 4 ");
    w.put_int(groups.offsets[i + 1] - groups.offsets[i]);
    w.put('\n');
    for (auto j = groups.offsets[i]; j < groups.offsets[i + 1]; ++j) {
      const auto t = static_cast<std::size_t>(groups.order[static_cast<std::size_t>(j)]);
      w.put_int(static_cast<std::int64_t>(t) + 1);
      for (std::int32_t v : tets.tets[t]) {
        w.put(' ');
        w.put_int(v + 1);
      }
      w.put('\n');
    }
  }
  std::int64_t tag = nt;
  for (std::size_t k = 0; k < nk; ++k) {
    w.put("2 ");
    w.put_int(static_cast<std::int64_t>(k + 1));
    w.put(" 2 ");
    w.put_int(ifs.offsets[k + 1] - ifs.offsets[k]);
    w.put('\n');
    for (auto j = ifs.offsets[k]; j < ifs.offsets[k + 1]; ++j) {
      w.put_int(++tag);
      for (std::int32_t v : ifs.faces[static_cast<std::size_t>(j)]) {
        w.put(' ');
        w.put_int(v + 1);
      }
      w.put('\n');
    }
  }
  w.put("$EndElements\n");
  return w.close();
}

}  // namespace labelmesh::io
