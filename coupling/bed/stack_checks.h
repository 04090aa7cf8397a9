#pragma once
// The integrity checks of a 3D image stack's files (image_stack.cpp), made before ITK reads them:
// a NIfTI file's header, size and voxels (truncation, NaN), a DICOM slice's pixel data and a
// series' slice positions, and the voxel size a header states. The TIFF and PNG structure checks
// are image_reader.h's. Each refuses with InputError (case_config.h) naming the file and "image".

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "image_stack.h"

namespace lbdem::coupling::detail {

// File names and the DICOM mark, as image_stack.cpp recognizes its formats.
std::string lower(std::string s);
bool endsWith(const std::string& s, const std::string& tail);
bool isDicomFile(const std::string& path);

// What a NIfTI-1, NIfTI-2 or Analyze header declares, checked: dimensions >= 1, the voxels'
// bytes, and the voxel size of the first three dimensions.
struct NiftiFacts {
  std::array<std::uint64_t, 3> size{1, 1, 1};
  std::array<double, 3> pixdimMm{0, 0, 0};
  int dims = 0;
  std::uint64_t voxels = 1, bytesPerVoxel = 1, voxOffset = 0;
  int datatype = 0;
  bool swap = false;
};

// The NIfTI file at path (its .img for a .hdr) holds all the voxels its header declares, and
// floating-point voxels are finite; streamed, nothing held. Returns the header's facts.
NiftiFacts checkNifti(const std::string& path, std::uint64_t maxVoxels);

// The header's voxel size [mm] (the first three axes), and the one ITK made of it: where either
// is no voxel size (0, negative, NaN, infinite, under 1 nm or over 1 m), the stack states none
// (spacing 0, and why in spacingIssue): packing.pixel_size must give it.
void checkSpacing(GreyVolume& v, const std::array<double, 3>& headerMm, const std::string& what);

struct DicomFacts {
  std::optional<std::array<double, 3>> position;      // (0020,0032) [mm]
  std::optional<std::array<double, 6>> orientation;   // (0020,0037)
  std::optional<std::array<double, 2>> pixelSpacing;  // (0028,0030): rows, then columns [mm]
  std::string pixelSpacingText;
};

// Refuses a DICOM file GDCM cannot read to its end, without pixel data, or with fewer bytes of
// pixel data than its rows, columns, samples, bits and frames declare; returns what the checks
// below need.
DicomFacts checkDicomFile(const std::string& file);

// The slices of a series (in the order GDCM sorted them) at distinct, evenly spaced positions
// along their normal, where every slice states its position and orientation; returns the gap
// [mm] (0 where unknown).
double checkDicomPositions(const std::string& folder, const std::vector<std::string>& files,
                           const std::vector<DicomFacts>& facts);

// Every DICOM file of the folder belongs to the series (GDCM leaves out a file it cannot read
// or one without pixel data: refused, naming it), and each one is checked.
std::vector<DicomFacts> checkDicomSeries(const std::string& folder,
                                         const std::vector<std::string>& names,
                                         const std::vector<std::string>& files);

// The voxel size a DICOM header states [mm]: its PixelSpacing (rows, then columns) for x and y,
// the slice gap (or ITK's) for z.
void checkDicomSpacing(GreyVolume& v, const std::string& file, const DicomFacts& f, double gapMm);

}  // namespace lbdem::coupling::detail
