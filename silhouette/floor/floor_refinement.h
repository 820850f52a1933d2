// Internal to silhouette_floor: the refinements FloorLabeller runs after the paper's
// slope rule when its Params ask for them (floor_labeller.h documents each). Not part of
// the library's contract.
#pragma once

#include <cstdint>
#include <vector>

#include "silhouette/floor/floor_labeller.h"
#include "silhouette/floor/floor_sweep.h"

namespace silhouette::internal {

// The candidates, floor points that lie more than max_foot_rise_m above their neighbour
// below (LabelAll finds them), become object unless their slope to their neighbour above
// (SlopeLabelAbove) is floor too.
void RejectFeetOfObjects(const SweepSetup& s, const std::vector<int>& candidates,
                         LabelGrid& labels);

// Floor points more than p.max_residual_m above their tile's plane become object (the
// GroundPlanes comment in floor_labeller.h). Requires p.tile_rows > 0.
void RejectAboveGroundPlanes(const SweepSetup& s, const FloorLabeller::Params::GroundPlanes& p,
                             LabelGrid& labels);

// Ceiling points lower than min_height_m above the floor (the median levelled height of
// the floor points; without any, the scanner) or not above the scanner become object
// (the min_ceiling_height_m comment in floor_labeller.h). Requires min_height_m > 0.
void RejectLowCeiling(const SweepSetup& s, double min_height_m, LabelGrid& labels);

// A floor or ceiling point becomes object when most of the `window` valid points below
// it in its sweep and most of the `window` above it (fewer at the sweep's ends, at least
// one) are object (the noise_window comment in floor_labeller.h). Requires window > 0.
void RejectNoiseLabels(const Scan& scan, int window, LabelGrid& labels);

}  // namespace silhouette::internal
