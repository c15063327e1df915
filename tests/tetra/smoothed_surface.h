// The surface the tetra tests mesh: extracted, smoothed with a short windowed sinc (10 iterations)
// and repaired as the pipeline does (a strong low pass can fold a junction fan on so coarse a
// phantom). Empty, with a failed expectation, when a step fails.
#pragma once

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/core/types.h"
#include "labelmesh/meshing/repair.h"

namespace labelmesh::tetra::testing_support {

inline SurfaceMesh smoothed_surface(const LabelVolume& v) {
  auto s = core::extract_surface(v, {});
  EXPECT_TRUE(s.ok()) << s.status().message();
  if (!s.ok()) return {};
  SurfaceMesh m = std::move(s).value();
  core::SmoothOptions so;
  so.iterations = 10;
  const std::vector<Vec3> raw = m.points;
  EXPECT_TRUE(core::smooth_surface(m, so).ok());
  EXPECT_TRUE(meshing::repair_self_intersections(m, raw).ok());
  return m;
}

}  // namespace labelmesh::tetra::testing_support
