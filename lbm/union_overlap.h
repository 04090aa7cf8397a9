#pragma once
// The volume (3D) or area (2D) that the union of several overlapping balls covers in an
// axis-aligned box: the solid fraction of a lattice cell under a clump, a rigid body of
// overlapping spheres (disks), which a cell inside two of its spheres counts once.
//
// Method: the box is classified against each ball (outside it, inside it, or cut by its
// surface). Inside any ball: the whole box; cut by one ball alone: that ball's exact overlap
// (sphereBoxOverlap, diskRectangleOverlap); cut by several: split into 2^D halves and each
// classified again, down to `depth` levels, where the boxes still cut by two surfaces or more
// (along the curve where the surfaces meet) take the mean of the bounds max_i V_i and
// min(sum_i V_i, |box|). The error is then at most half the gap of those bounds over the boxes
// of the last level that two surfaces cut; test_union_overlap measures it.

namespace lbdem::lbm {

struct Ball {
  double x = 0, y = 0, z = 0, r = 0;  // z unused in 2D
};

// dimension 2: disks and rectangles ([x0, x1] x [y0, y1]; z0, z1 unused); 3: spheres and boxes.
double unionBoxOverlap(const Ball* balls, int count, int dimension, double x0, double y0, double z0,
                       double x1, double y1, double z1, int depth = 5);

}  // namespace lbdem::lbm
