// What a server recognises once before it reports SERVING: a synthetic scan (a
// person-sized box on a floor) and a synthetic stereo pair (a coloured box on a grey
// wall), run against every model it serves, so the first client's call does not pay for
// first use (the models' pages, the allocator's pools, OpenCV's lazily built tables) and
// a model that cannot run is found before traffic reaches the replica. Pure functions.
#pragma once

#include "silhouette/scan/scan.h"
#include "silhouette/stereo/recognise/stereo_measurer.h"

namespace silhouette {

// A 1.7 x 0.5 x 0.4 m box standing 3 m ahead of a scanner 1 m above the floor, seen by
// 180 x 90 beams over 90 x 60 deg (x forward, z up; invalid where no surface is hit).
Scan WarmUpScan();

// A 320 x 240 rectified pair (fx 300 px, 12 cm baseline): a two-colour box 1.5 m away
// in front of a flat grey wall at 3 m.
StereoPair WarmUpPair();

}  // namespace silhouette
