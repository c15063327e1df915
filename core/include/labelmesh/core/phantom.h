// Built-in test phantom: a liver-like solid split into 8 segments by non-axis-aligned planes,
// with a tube-shaped vessel label running through several segments. Deterministic.
#pragma once

#include "labelmesh/core/types.h"

namespace labelmesh::core {

// Labels: 1..8 segments, 9 the vessel, 0 background. Isotropic spacing of 200/size mm, so the
// phantom is about 20 cm across whatever the size. `size` >= 8.
LabelVolume make_liver_phantom(int size = 64);

}  // namespace labelmesh::core
