// Sub-voxel start positions for the domain-junction curves of a raw surface.
//
// The raw surface's nodes lie on the voxel lattice (cell, face and edge mid-points). Domain and
// interface nodes sit on average on the true boundary, and the smoothing's low pass keeps them
// there. Domain-junction nodes do not: a node where two materials meet the background exists only
// where the voxels around it hold both materials, so it is found where most of them are material,
// inside the true outer boundary. On a ball cut by oblique planes (core/analytic_phantoms.h) the
// raw domain-junction nodes lie 0.14 voxel inside the sphere on average, against 0.002 for the
// domain nodes, and the smoothing, which moves curve nodes only along their curves, keeps that
// bias (0.12 voxel): the patches bend towards their rims.
//
// domain_junction_offsets moves each such node to where the trilinear interpolant of the material
// indicator (label != 0) crosses one half: one Newton step from the node along the interpolant's
// gradient (central differences of half a voxel, in mm), at most half a voxel along each image
// axis. That is how marching cubes would place the outer boundary there; the selection bias goes
// (0.02 voxel left on the phantom above).
//
// That rule is right where the outer boundary runs on smoothly across the curve (a T: an inner
// interface ending on it, as Couinaud planes on the liver's surface or parcels on the cortex). It
// is wrong at a crease, where two materials that touch meet the background in a Y: there the
// lattice nodes lie outside the true curve (+0.095 voxel on two touching balls, a 96-degree
// crease) and the half crossing farther out still (+0.25). So a node is moved only where the
// raw surface's background triangles of its two materials, summed over 8 rings around it (about
// 4 voxels), face within 20 degrees of each other, and not at all past 40 (linear in between).
// Measured on the raw surfaces (median / 5th-95th percentile): the cut ball 4.9 (1.3-11.5)
// degrees, the same with 0.6 x 0.6 x 1.3 mm voxels 6.4 (1.6-18.9), the touching balls 74.5
// (67.4-80.3). Nodes with three or more materials are left alone, and so are frozen nodes; the
// offsets taper to none over 6 rings towards both, so that a curve does not kink where it meets
// a node that stays on the lattice (without the taper the 40^3 demo's narrowest material wedge
// went from 28 to 3.5 degrees).
#pragma once

#include <vector>

#include "labelmesh/core/smooth.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

// Offsets (mm) for the domain-junction nodes of `raw` (node classes from extract_surface on
// `volume`, points still on its lattice), for SmoothOptions::start_offsets. Nodes whose
// neighbourhood gives no gradient, or whose interpolant is already one half, get none. Sorted by
// node; the same for any thread count.
std::vector<StartOffset> domain_junction_offsets(const SurfaceMesh& raw, const LabelVolume& volume, int threads = 0);

}  // namespace labelmesh::core
