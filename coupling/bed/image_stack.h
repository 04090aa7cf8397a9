#pragma once
// Reading a 3D image stack of a packed column (a CT or MRI scan) for the sphere packing
// (stack_packing.cpp): a DICOM series, a NIfTI volume, a multi-page TIFF or a folder of 2D
// slices, read by ITK's readers into grey levels in [0, 1] of the full scale. ITK stays in
// image_stack.cpp. Errors are InputError (case_config.h) naming the stack and the key "image".
//
// Voxel (i, j, k) is column i, row j of slice k, as the file stores them (ITK's index order;
// the file's origin and direction cosines are not applied); x runs along i, y along j, z along k.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lbdem::coupling {

// Caps (docs/column.md, Packings from a 3D scan): voxels of a stack, checked from the headers
// before the voxels are read (the sphere finder's peak is about 21.5 bytes per voxel: 4.3 GB at
// the cap), and slices of a folder.
constexpr std::uint64_t kMaxStackVoxels = 200'000'000;
constexpr std::size_t kMaxStackSlices = 20'000;

struct GreyVolume {
  std::array<int, 3> size{};        // voxels along x, y, z
  std::array<double, 3> spacing{};  // [m] as the header states it; 0 where the format has none
  std::string format;               // "DICOM series", "NIfTI", "multi-page TIFF", ...
  // Where the header states a voxel size that is none (0, NaN, infinite, under 1 nm or over 1 m
  // along an axis): what it states, in words (spacing is then 0, as for a format without one).
  std::string spacingIssue;
  std::vector<float> grey;  // [0, 1] of the full scale, i fastest, then j, then k
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * size[1] + j) * size[0] + i;
  }
};

// Whether path names what readImageStack reads as a stack: a directory, a NIfTI file (.nii,
// .nii.gz, .hdr), a DICOM file (.dcm or the DICM mark), or a TIFF with more than one page.
bool isImageStack(const std::string& path);

// The stack at path:
//  - a directory: the DICOM series in it (sorted by slice position; one series only), or else
//    its PNG and TIFF files as slices, in the natural order of their names (slice 2 before 10);
//  - a NIfTI volume (.nii, .nii.gz, or an Analyze/NIfTI .hdr with its .img);
//  - a DICOM file (one multi-frame volume), or a multi-page TIFF (a page per slice).
// The levels: unsigned integers over their full scale (255, 65535, ...); signed integers (CT
// numbers) from the type's lowest to its highest; floating point as they are, which must be in
// [0, 1]; colour as its luminance. The spacing is the header's for DICOM and NIfTI (ITK reports
// millimetres), none for TIFF and PNG. Refuses a missing path, an empty folder, a folder of
// several DICOM series, slices of different sizes, a single 2D image, more than maxVoxels voxels
// or kMaxStackSlices slices (from the headers, before reading), what ITK cannot read (one line),
// floating-point levels outside [0, 1] or not finite.
GreyVolume readImageStack(const std::string& path, std::uint64_t maxVoxels = kMaxStackVoxels);

enum class StackFormat { Nifti, MultiPageTiff, PngSlices, DicomSeries };

// Writes the volume's grey levels (spacing in metres) as an 8-bit stack: a NIfTI volume or a
// multi-page TIFF at the file path, or PNG slices slice_0000.png ... or a DICOM series
// slice_0000.dcm ... (positions, spacing and one series UID in each) in the folder path, which
// is created. Throws std::runtime_error naming the path when it cannot be written (tests, and
// stacks rendered from known packings).
void writeImageStack(const GreyVolume& volume, const std::string& path, StackFormat format);

}  // namespace lbdem::coupling
