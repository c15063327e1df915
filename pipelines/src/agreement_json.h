// The "agreement" section of report.json, built from meshing::AgreementReport (internal to
// pipelines/: used by run_pipeline and by `labelmesh validate`).
#pragma once

#include <nlohmann/json.hpp>

#include "labelmesh/core/types.h"
#include "labelmesh/meshing/agreement.h"

namespace labelmesh::pipelines {

// Distances are given in mm and in voxels (mm divided by the smallest spacing of `volume`).
// Infinite distances (a label absent from the mesh or the input) are written as null.
nlohmann::ordered_json agreement_json(const meshing::AgreementReport& report, const LabelVolume& volume,
                                      const LabelTable& table);

}  // namespace labelmesh::pipelines
