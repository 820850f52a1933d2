// The largest distance between two vertices of a mesh: the ground truth for the 3D scale
// D of the stereo pipeline (Byeon 2010 sec. 3.4: D = the maximum pairwise Euclidean
// distance of the matched curve features, which lie on the object's outline, so the
// best D can reach is the object's own maximum vertex-pair distance). Rigid motions
// keep it: the value of a mesh in its object frame is that of every placed copy.
// Plain function: thread-safe.
#pragma once

#include "tools/sim/triangle_mesh.h"

namespace silhouette::sim {

// max |v_i - v_j| over the vertices used by some triangle; 0 for fewer than two. Exact
// (no sampling): the vertices that could reach beyond a lower bound found from the
// extreme vertices along 13 directions are compared by brute force, pruned by the bound
// |v_i - v_j| <= |v_i - c| + |v_j - c| around the box centre c. Milliseconds on the
// catalogue's meshes (a few times 10^4 vertices).
double MaxVertexDistance(const TriangleMesh& mesh);

}  // namespace silhouette::sim
