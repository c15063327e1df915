// Label volumes whose true interfaces are known analytically, so that smoothing, placement and
// simplification can be measured against the truth (core/truth_error.h). Each phantom voxelises
// its shapes at the voxel centres; its `truth` gives the true interface between two labels.
#pragma once

#include <functional>
#include <string>

#include "labelmesh/core/types.h"

namespace labelmesh::core {

// The true interface between labels a and b near point p (mm): its distance from p (mm) and its
// unit normal pointing from a into b. Returns false when a and b share no true interface (e.g.
// two segments of a cut ball that only meet along a junction line).
using TruthFunction =
    std::function<bool(Label a, Label b, const Vec3& p, double* distance, Vec3* normal)>;

struct AnalyticPhantom {
  std::string name;
  LabelVolume volume;
  TruthFunction truth;
};

// A ball of radius 0.4 * n voxels (along the first axis' spacing) centred in an n^3 grid, cut
// by three oblique planes through points near its centre into 8 labels (1..8). spacing in mm;
// the grid may be anisotropic (then the ball stays round in mm and the grid gets more or fewer
// slices: dims = ceil(n * spacing[0] / spacing[a])).
AnalyticPhantom make_cut_ball_phantom(int n, const Vec3& spacing = {1, 1, 1});

// Two overlapping balls (radius 0.3 * n voxels, centres 0.4 * n apart along an oblique axis),
// labels 1 and 2, split by the plane between them: like two organs that touch. Where their
// spheres meet, the outer boundary has a concave crease (the background's wedge is 96 degrees)
// and the curve of labels 1, 2 and background is a Y, unlike the cut ball's T (a plane ending on
// a smooth sphere).
AnalyticPhantom make_touching_balls_phantom(int n, const Vec3& spacing = {1, 1, 1});

// Three nested spheres (radii 0.42, 0.28 and 0.14 of n voxels): labels 1 (outer shell), 2, 3.
AnalyticPhantom make_nested_spheres_phantom(int n, const Vec3& spacing = {1, 1, 1});

// A torus (major radius 0.3 n, minor 0.12 n voxels) tilted against the grid axes: label 1.
AnalyticPhantom make_torus_phantom(int n, const Vec3& spacing = {1, 1, 1});

// A thin straight tube (a capsule: a segment with round caps) of the given radius (voxels, e.g.
// 1.5) along an oblique axis spanning most of the grid: label 1, like a small vessel.
AnalyticPhantom make_tube_phantom(int n, double radius_voxels, const Vec3& spacing = {1, 1, 1});

}  // namespace labelmesh::core
