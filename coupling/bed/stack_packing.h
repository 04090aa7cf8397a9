#pragma once
// A packing of spheres from a 3D image stack of a packed column (a CT or MRI scan; paper,
// sections 5.1-5.2, in 3D): the stack (image_stack.h) is binarised, the spheres are found on its
// 3D distance map and each is refined by a least-squares sphere through its sub-voxel boundary
// (stack_packing.cpp). The spheres go to a particle file as the disks of a section do
// (image_packing.h, whose options and result this shares).
//
// Coordinates: voxel (i, j, k) covers [i, i+1] x [j, j+1] x [k, k+1] voxels; in SI the stack's
// corner is (0, 0, 0) and x = (i-coordinate) * s_x, and so on for y and z (s the voxel size).

#include "image_packing.h"
#include "image_stack.h"

namespace lbdem::coupling {

// options.image: the stack (image_stack.h); options.pixelSize: the voxel size [m], or 0 for the
// spacing the stack's header states (DICOM, NIfTI; anisotropic spacing is kept); the method is
// the distance map's (Hough's is 2D only). The result's fits are in voxels of the smallest
// spacing; width, height and depth count voxels. Throws InputError naming the stack as
// packingFromImage does, and for a stack that states no spacing when none is given
// (key "pixel_size").
ImagePacking packingFromStack(const ImagePackingOptions& options);
// The same from a volume already read (tests): options.image only names it in messages.
ImagePacking packingFromVolume(GreyVolume volume, const ImagePackingOptions& options);

// The stack's voxel size along x, y, z [m]: options.pixelSize where given (a warning where the
// header states another), else the header's; refused (InputError, key "pixel_size") where
// neither states one.
std::array<double, 3> stackSpacing(const GreyVolume& volume, const ImagePackingOptions& options,
                                   std::vector<std::string>& warnings);
// The grey level that splits the solid from the pore on levels with the solid bright
// (1 - grey where options.solidIsDark): options.threshold (turned round for a dark solid) or
// Otsu's; a voxel is solid above it. Refuses a uniform stack when Otsu's is asked for.
double stackSolidLevel(const std::vector<float>& solidBright, const ImagePackingOptions& options);

// Renders spheres (SI, the convention above) into a grey volume of size voxels of voxelSize [m]:
// each voxel gets the volume the spheres cover in it (exact, lbm::sphereBoxOverlap; overlaps
// added, at most full), solid 1 and pore 0 (the other way round if solidIsDark). Throws
// std::runtime_error for a voxel size or stack size not > 0.
GreyVolume renderSpheres(const std::vector<Particle>& spheres, double voxelSize,
                         const std::array<int, 3>& size, bool solidIsDark = false);

}  // namespace lbdem::coupling
