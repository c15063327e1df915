// Element sizing of the labelled surface: a target edge length in mm, one for everything and
// optionally one per label. The simplifier's sizing mode (SimplifyOptions::sizing) collapses the
// edges shorter than 4/5 of the target and refuses collapses that would make an edge longer than
// 4/3 of it; split_long_edges (edge_split.h) splits those longer than 4/3 of it. These are the
// bounds of Botsch and Kobbelt's isotropic remeshing ("A remeshing approach to multiresolution
// modeling", SGP 2004), for which 4/5 and 4/3 keep a split and a collapse from undoing each
// other. The tets follow the same sizing through TetGen's regional volume bound.
#pragma once

#include <map>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct EdgeSizing {
  // mm; 0 = sizing off (labels listed in per_label still get theirs).
  double edge_length = 0;
  // mm per label; overrides edge_length for that label. Values must be > 0.
  std::map<Label, double> per_label;

  bool enabled() const { return edge_length > 0 || !per_label.empty(); }
  // The target for one label: its own, else edge_length; 0 when it has none.
  double for_label(Label l) const {
    const auto it = per_label.find(l);
    return it != per_label.end() ? it->second : edge_length;
  }
};

// Lower and upper bounds on an edge's length, relative to its target.
inline constexpr double kSizingShortFactor = 4.0 / 5.0;
inline constexpr double kSizingLongFactor = 4.0 / 3.0;

// Per point, its target edge length: the smallest target among the materials (labels other
// than the background) of the triangles around it, so that a thin label between two coarse
// ones keeps its own size where they meet. 0 where none of those labels has a target (the
// point's edges are then left as they are). Points in no triangle get 0.
std::vector<double> point_edge_lengths(const SurfaceMesh& mesh, const EdgeSizing& sizing);

// Thin labels keep several elements across: each label without a target of its own in
// `sizing.per_label` gets min(edge_length, max(thickness / elements_across, floor)). A closed
// piece's thickness is 4 V / A (V its volume, A its boundary's area: the diameter of a long tube,
// twice a sheet's thickness, two thirds of a ball's diameter); a label's is the volume-weighted
// median over its pieces, so that the specks of a noisy segmentation leave a thick label alone.
// `floor` (mm) keeps the caps from refining below what the input resolves (the pipeline passes
// half the smallest voxel spacing, the raw surface's edge length). `thickness`, when given,
// receives every label's thickness. Returns `sizing` unchanged when edge_length is 0 or
// elements_across <= 0.
EdgeSizing cap_by_thickness(const SurfaceMesh& mesh, const EdgeSizing& sizing, double elements_across,
                            double floor = 0, std::map<Label, double>* thickness = nullptr);

// An edge's target from its end points' targets: the smaller one that is set, 0 if neither is.
inline double edge_target(double a, double b) {
  if (a <= 0) return b;
  if (b <= 0) return a;
  return a < b ? a : b;
}

}  // namespace labelmesh::meshing
