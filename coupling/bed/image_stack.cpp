// A 3D image stack through ITK's readers (image_stack.h). The reader for each kind of stack is
// named here (ITK's IO factories are not registered), so only the formats documented are read.
// The checks of each file's integrity, before ITK reads it, are stack_checks.cpp's.

#include "image_stack.h"

#include <fmt/format.h>
#include <gdcmAttribute.h>
#include <gdcmTrace.h>
#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesReader.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkNiftiImageIO.h>
#include <itkPNGImageIO.h>
#include <itkTIFFImageIO.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "case_config.h"
#include "image_reader.h"
#include "quiet_stderr.h"
#include "stack_checks.h"

namespace lbdem::coupling {

namespace {

namespace fs = std::filesystem;
using detail::checkDicomFile;
using detail::checkDicomPositions;
using detail::checkDicomSeries;
using detail::checkDicomSpacing;
using detail::checkNifti;
using detail::checkSpacing;
using detail::DicomFacts;
using detail::endsWith;
using detail::isDicomFile;
using detail::lower;
using detail::NiftiFacts;
using detail::QuietStderr;
using FloatVolume = itk::Image<float, 3>;
using Component = itk::IOComponentEnum;

// GDCM and ITK print warnings of several lines each (a missing optional tag, say) to the
// console; lbdem speaks for itself, in its own lines.
void quietLibraries() {
  gdcm::Trace::WarningOff();
  gdcm::Trace::ErrorOff();
  gdcm::Trace::DebugOff();
  itk::Object::GlobalWarningDisplayOff();
}

[[noreturn]] void refuse(const std::string& path, const std::string& message) {
  throw InputError(path, "image", message);
}

bool isNiftiName(const std::string& path) {
  const std::string l = lower(path);
  return endsWith(l, ".nii") || endsWith(l, ".nii.gz") || endsWith(l, ".hdr");
}

bool isTiffName(const std::string& path) {
  const std::string l = lower(path);
  return endsWith(l, ".tif") || endsWith(l, ".tiff");
}

bool isPngName(const std::string& path) { return endsWith(lower(path), ".png"); }

// The first line of an ITK exception's description (its text runs over several lines), without
// ITK's prefix.
std::string firstLine(const itk::ExceptionObject& e) {
  std::string d = e.GetDescription();
  const auto nl = d.find('\n');
  if (nl != std::string::npos) d.resize(nl);
  // "ITK ERROR: NiftiImageIO(0x5609...): what": the class and its address say nothing to a user,
  // nor does "ITK ERROR: " alone.
  const std::string prefix = "ITK ERROR: ";
  if (d.rfind(prefix, 0) == 0) {
    d.erase(0, prefix.size());
    const auto close = d.find("): ");
    const auto open = d.find('(');
    if (close != std::string::npos && open != std::string::npos && open < close &&
        d.find(' ') > open)
      d.erase(0, close + 3);
  }
  if (d.find("orthonormal direction cosines") != std::string::npos)
    d = "its orientation (qform or sform) is not a rotation: ITK reads only orthonormal direction "
        "cosines";
  return d;
}

// Natural order of file names: runs of digits compare as numbers, so slice_2 comes before
// slice_10.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i1 = i, j1 = j;
      while (i1 < a.size() && std::isdigit(static_cast<unsigned char>(a[i1]))) ++i1;
      while (j1 < b.size() && std::isdigit(static_cast<unsigned char>(b[j1]))) ++j1;
      std::string na = a.substr(i, i1 - i), nb = b.substr(j, j1 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i1;
      j = j1;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

// Scale of the levels of a component type: grey = (v - low) / (high - low); floating point has
// none (low = 0, high = 1, and the levels must lie in [0, 1]).
struct Scale {
  double low = 0, high = 1;
  bool floating = false;
};

template <class T>
Scale integerScale() {
  return {static_cast<double>(std::numeric_limits<T>::lowest()),
          static_cast<double>(std::numeric_limits<T>::max()), false};
}

Scale scaleOf(Component c, const std::string& path) {
  switch (c) {
    case Component::UCHAR:
      return integerScale<unsigned char>();
    case Component::CHAR:
      return integerScale<signed char>();
    case Component::USHORT:
      return integerScale<unsigned short>();
    case Component::SHORT:
      return integerScale<short>();
    case Component::UINT:
      return integerScale<unsigned int>();
    case Component::INT:
      return integerScale<int>();
    case Component::ULONG:
      return integerScale<unsigned long>();
    case Component::LONG:
      return integerScale<long>();
    case Component::ULONGLONG:
      return integerScale<unsigned long long>();
    case Component::LONGLONG:
      return integerScale<long long>();
    case Component::FLOAT:
    case Component::DOUBLE:
    case Component::LDOUBLE:
      return {0, 1, true};
    default:
      refuse(path, "the voxels are of an unknown type");
  }
}

// What the header of one file says: its size (a 2D file has one slice), spacing [mm] and the
// type of its levels.
struct Header {
  std::array<std::uint64_t, 3> size{1, 1, 1};
  std::array<double, 3> spacingMm{0, 0, 0};
  Component component = Component::UNKNOWNCOMPONENTTYPE;
};

Header readHeader(itk::ImageIOBase* io, const std::string& file, const std::string& what) {
  Header h;
  try {
    const QuietStderr quiet;
    io->SetFileName(file);
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    refuse(file, fmt::format("cannot be read as {}: {}", what, firstLine(e)));
  }
  const unsigned dims = io->GetNumberOfDimensions();
  if (dims < 2 || dims > 3)
    refuse(file, fmt::format("a {} image of {} dimensions; a stack has 2D slices or 3 "
                             "dimensions",
                             what, dims));
  for (unsigned a = 0; a < dims; ++a) {
    h.size[a] = io->GetDimensions(a);
    h.spacingMm[a] = io->GetSpacing(a);
  }
  h.component = io->GetComponentType();
  return h;
}

void checkVoxels(const std::string& path, const std::array<std::uint64_t, 3>& size,
                 std::uint64_t maxVoxels) {
  for (auto n : size)
    if (n == 0) refuse(path, "the stack has no voxels");
  if (size[0] > maxVoxels || size[1] > maxVoxels || size[2] > maxVoxels ||
      size[0] * size[1] > maxVoxels || size[0] * size[1] * size[2] > maxVoxels) {
    refuse(path, fmt::format("{} x {} x {} voxels, over the {} voxels lbdem reads (crop or "
                             "bin the stack)",
                             size[0], size[1], size[2], maxVoxels));
  }
}

// Reads with reader (set up with its IO and file names) and converts to the full scale.
template <class Reader>
GreyVolume convert(Reader* reader, const std::string& path, const Header& h, bool spacingKnown,
                   std::string format) {
  try {
    const QuietStderr quiet;
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    refuse(path, fmt::format("cannot be read as {}: {}", format, firstLine(e)));
  } catch (const std::bad_alloc&) {
    throw std::runtime_error(fmt::format("{}: out of memory reading the stack", path));
  }
  FloatVolume::Pointer image = reader->GetOutput();
  const auto region = image->GetLargestPossibleRegion().GetSize();
  GreyVolume v;
  v.format = std::move(format);
  for (int a = 0; a < 3; ++a) {
    v.size[a] = static_cast<int>(region[a]);
    v.spacing[a] = spacingKnown ? image->GetSpacing()[a] * 1e-3 : 0.0;
  }
  if (v.size[2] < 2)
    refuse(path,
           "a single 2D image, not a stack: a 3D case needs a DICOM series, a NIfTI "
           "volume, a multi-page TIFF or a folder of slices");
  const Scale s = scaleOf(h.component, path);
  const float* src = image->GetBufferPointer();
  const std::size_t n = static_cast<std::size_t>(v.size[0]) * v.size[1] * v.size[2];
  v.grey.resize(n);
  const double span = s.high - s.low;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = src[k];
    if (s.floating && !(x >= 0.0 && x <= 1.0)) {
      refuse(path, fmt::format("floating-point levels must lie in [0, 1]; found {} (rescale "
                               "the stack, or save it as integers)",
                               x));
    }
    v.grey[k] = static_cast<float>((x - s.low) / span);
  }
  return v;
}

GreyVolume readFile(itk::ImageIOBase* io, const std::string& path, std::uint64_t maxVoxels,
                    bool spacingKnown, const std::string& format) {
  const Header h = readHeader(io, path, format);
  checkVoxels(path, h.size, maxVoxels);
  auto reader = itk::ImageFileReader<FloatVolume>::New();
  reader->SetImageIO(io);
  reader->SetFileName(path);
  return convert(reader.GetPointer(), path, h, spacingKnown, format);
}

GreyVolume readSeries(itk::ImageIOBase* io, const std::string& folder,
                      const std::vector<std::string>& files, std::uint64_t maxVoxels,
                      bool spacingKnown, const std::string& format) {
  if (files.size() > kMaxStackSlices)
    refuse(folder,
           fmt::format("{} slices, over the {} lbdem reads", files.size(), kMaxStackSlices));
  Header h = readHeader(io, files.front(), format);
  if (h.size[2] != 1)
    refuse(files.front(), fmt::format("a slice of {} pages in a folder of slices", h.size[2]));
  h.size[2] = files.size();
  checkVoxels(folder, h.size, maxVoxels);
  for (const auto& f : files) {
    const Header other = readHeader(io, f, format);
    if (other.size[0] != h.size[0] || other.size[1] != h.size[1] || other.size[2] != 1) {
      refuse(f, fmt::format("{} x {} pixels, while {} has {} x {}: the slices of a stack have "
                            "one size",
                            other.size[0], other.size[1], files.front(), h.size[0], h.size[1]));
    }
    if (other.component != h.component)
      refuse(f, fmt::format("its levels are of another type than those of {}", files.front()));
  }
  auto reader = itk::ImageSeriesReader<FloatVolume>::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  return convert(reader.GetPointer(), folder, h, spacingKnown, format);
}

// PNG slices, each read and decoded on its own (image_reader.h: its structure checked, decoded
// by OpenCV, whose libpng errors come back as a failed decoding; ITK's PNG reader aborts the
// process on a damaged file). The first slice's header sizes the stack before any is decoded.
GreyVolume readPngSlices(const std::string& folder, const std::vector<std::string>& files,
                         std::uint64_t maxVoxels) {
  if (files.size() > kMaxStackSlices)
    refuse(folder,
           fmt::format("{} slices, over the {} lbdem reads", files.size(), kMaxStackSlices));
  GreyVolume v;
  v.format = "PNG slices";
  for (std::size_t k = 0; k < files.size(); ++k) {
    const std::string& f = files[k];
    const std::string bytes = detail::readImageFile(f);
    if (k == 0) {
      const auto size = detail::headerSize(bytes);
      if (size) checkVoxels(folder, {size->width, size->height, files.size()}, maxVoxels);
    }
    const cv::Mat grey = detail::decodeGrey(bytes, f);
    if (k == 0) {
      checkVoxels(folder,
                  {static_cast<std::uint64_t>(grey.cols), static_cast<std::uint64_t>(grey.rows),
                   files.size()},
                  maxVoxels);
      v.size = {grey.cols, grey.rows, static_cast<int>(files.size())};
      v.grey.resize(static_cast<std::size_t>(grey.cols) * grey.rows * files.size());
    } else if (grey.cols != v.size[0] || grey.rows != v.size[1]) {
      refuse(f, fmt::format("{} x {} pixels, while {} has {} x {}: the slices of a stack have "
                            "one size",
                            grey.cols, grey.rows, files.front(), v.size[0], v.size[1]));
    }
    for (int j = 0; j < grey.rows; ++j) {
      const float* row = grey.ptr<float>(j);
      std::copy(row, row + grey.cols, v.grey.begin() + v.index(0, j, static_cast<int>(k)));
    }
  }
  if (v.size[2] < 2)
    refuse(folder,
           "a single 2D image, not a stack: a 3D case needs a DICOM series, a NIfTI "
           "volume, a multi-page TIFF or a folder of slices");
  return v;
}

GreyVolume readFolder(const std::string& folder, std::uint64_t maxVoxels) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || !entry.is_regular_file(ec)) continue;
    names.push_back(entry.path().string());
  }
  if (ec) refuse(folder, fmt::format("the folder cannot be read: {}", ec.message()));
  const bool dicom = std::any_of(names.begin(), names.end(), isDicomFile);
  if (dicom) {
    auto series = itk::GDCMSeriesFileNames::New();
    series->SetUseSeriesDetails(false);
    std::vector<std::string> uids;
    try {
      const QuietStderr quiet;
      series->SetDirectory(folder);
      uids = series->GetSeriesUIDs();
    } catch (const itk::ExceptionObject& e) {
      refuse(folder, fmt::format("its DICOM files cannot be read: {}", firstLine(e)));
    }
    if (uids.empty()) refuse(folder, "no DICOM series in the folder");
    if (uids.size() > 1) {
      refuse(folder, fmt::format("{} DICOM series in one folder (the first: {}); give the "
                                 "folder of one series",
                                 uids.size(), uids.front()));
    }
    const std::vector<std::string> files = series->GetFileNames(uids.front());
    if (files.empty()) refuse(folder, "no DICOM series in the folder");
    const std::vector<DicomFacts> facts = checkDicomSeries(folder, names, files);
    auto io = itk::GDCMImageIO::New();
    if (files.size() == 1) {
      GreyVolume v = readFile(io, files.front(), maxVoxels, true, "DICOM");
      checkDicomSpacing(v, files.front(), facts.front(), 0);
      return v;
    }
    const double gap = checkDicomPositions(folder, files, facts);
    GreyVolume v = readSeries(io, folder, files, maxVoxels, true, "DICOM series");
    checkDicomSpacing(v, files.front(), facts.front(), gap);
    return v;
  }
  std::vector<std::string> png, tiff;
  for (const auto& n : names) {
    if (isPngName(n)) png.push_back(n);
    if (isTiffName(n)) tiff.push_back(n);
  }
  if (png.empty() && tiff.empty())
    refuse(folder, "no DICOM series and no PNG or TIFF slices in the folder");
  if (!png.empty() && !tiff.empty())
    refuse(folder, fmt::format("{} PNG and {} TIFF files: the slices of a stack have one format",
                               png.size(), tiff.size()));
  std::vector<std::string>& files = png.empty() ? tiff : png;
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
  if (png.empty()) {
    for (const auto& f : files)
      if (const auto damage = detail::fileDamage(f))
        refuse(f, fmt::format("cannot be read as a TIFF slice: {}", *damage));
    auto io = itk::TIFFImageIO::New();
    return readSeries(io, folder, files, maxVoxels, false, "TIFF slices");
  }
  return readPngSlices(folder, files, maxVoxels);
}

using ByteVolume = itk::Image<unsigned char, 3>;
using ByteSlice = itk::Image<unsigned char, 2>;

ByteVolume::Pointer toBytes(const GreyVolume& v) {
  auto image = ByteVolume::New();
  ByteVolume::SizeType size;
  ByteVolume::SpacingType spacing;
  for (int a = 0; a < 3; ++a) {
    size[a] = static_cast<itk::SizeValueType>(v.size[a]);
    spacing[a] = v.spacing[a] > 0 ? v.spacing[a] * 1e3 : 1.0;  // ITK's millimetres
  }
  image->SetRegions(ByteVolume::RegionType(size));
  image->SetSpacing(spacing);
  image->Allocate();
  unsigned char* dst = image->GetBufferPointer();
  for (std::size_t k = 0; k < v.grey.size(); ++k)
    dst[k] = static_cast<unsigned char>(std::lround(255.0 * std::clamp(v.grey[k], 0.0f, 1.0f)));
  return image;
}

std::vector<std::string> sliceNames(const std::string& folder, int count, const char* extension) {
  std::vector<std::string> names;
  for (int k = 0; k < count; ++k)
    names.push_back((fs::path(folder) / fmt::format("slice_{:04d}.{}", k, extension)).string());
  return names;
}

// One dictionary per slice of a DICOM series: what GDCMSeriesFileNames sorts by and
// GDCMImageIO reads the spacing from (image position, orientation, pixel spacing, slice
// thickness), one series and study.
// The series UID is made from the folder's path, so two folders written hold two series.
std::vector<itk::MetaDataDictionary> dicomDictionaries(const GreyVolume& v,
                                                       const std::string& folder) {
  const double sx = v.spacing[0] * 1e3, sy = v.spacing[1] * 1e3, sz = v.spacing[2] * 1e3;
  const std::string series = fmt::format("1.2.826.0.1.3680043.2.1125.7.1.{}",
                                         std::hash<std::string>{}(folder) % 1000000000);
  const std::string study = "1.2.826.0.1.3680043.2.1125.7.2";
  std::vector<itk::MetaDataDictionary> dicts(static_cast<std::size_t>(v.size[2]));
  for (int k = 0; k < v.size[2]; ++k) {
    auto& d = dicts[static_cast<std::size_t>(k)];
    const auto set = [&](const char* tag, const std::string& value) {
      itk::EncapsulateMetaData<std::string>(d, tag, value);
    };
    set("0008|0060", "CT");
    set("0008|0016", "1.2.840.10008.5.1.4.1.1.2");  // CT image storage
    set("0008|0018", fmt::format("{}.{}", series, k + 1));
    set("0020|000d", study);
    set("0020|000e", series);
    set("0020|0013", std::to_string(k + 1));
    set("0020|0032", fmt::format("0\\0\\{:.6f}", k * sz));
    set("0020|0037", "1\\0\\0\\0\\1\\0");
    set("0028|0004", "MONOCHROME2");
    set("0028|0030", fmt::format("{:.6f}\\{:.6f}", sy, sx));  // row spacing, then column
    set("0018|0050", fmt::format("{:.6f}", sz));
    set("0018|0088", fmt::format("{:.6f}", sz));
  }
  return dicts;
}

}  // namespace

bool isImageStack(const std::string& path) {
  quietLibraries();
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  if (isNiftiName(path)) return true;
  if (!fs::is_regular_file(path, ec)) return false;
  if (isDicomFile(path)) return true;
  if (!isTiffName(path)) return false;
  // A TIFF whose directories declare several pages is a stack, even where it is damaged (then
  // refused as such by readImageStack, not read as the 2D section of its first page).
  std::uint64_t pages = 0;
  detail::fileDamage(path, &pages);
  if (pages > 1) return true;
  auto io = itk::TIFFImageIO::New();
  try {
    const QuietStderr quiet;
    io->SetFileName(path);
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject&) {
    return false;
  }
  return io->GetNumberOfDimensions() == 3 && io->GetDimensions(2) > 1;
}

GreyVolume readImageStack(const std::string& path, std::uint64_t maxVoxels) {
  quietLibraries();
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status))
    refuse(path,
           "no such file or folder (the image stack: a DICOM series, NIfTI, multi-page "
           "TIFF or a folder of slices)");
  if (fs::is_directory(status)) return readFolder(path, maxVoxels);
  if (!fs::is_regular_file(status)) refuse(path, "not a regular file or a folder");
  if (isNiftiName(path)) {
    const NiftiFacts facts = checkNifti(path, maxVoxels);
    auto io = itk::NiftiImageIO::New();
    GreyVolume v = readFile(io, path, maxVoxels, true, "NIfTI");
    checkSpacing(v, facts.pixdimMm, "the NIfTI header states a voxel size (pixdim) of");
    return v;
  }
  if (isDicomFile(path)) {
    const DicomFacts facts = checkDicomFile(path);
    auto io = itk::GDCMImageIO::New();
    GreyVolume v = readFile(io, path, maxVoxels, true, "DICOM");
    checkDicomSpacing(v, path, facts, 0);
    return v;
  }
  if (isTiffName(path)) {
    if (const auto damage = detail::fileDamage(path))
      refuse(path, fmt::format("cannot be read as a multi-page TIFF: {}", *damage));
    auto io = itk::TIFFImageIO::New();
    return readFile(io, path, maxVoxels, false, "multi-page TIFF");
  }
  refuse(path,
         "not an image stack lbdem reads: a folder (a DICOM series or PNG or TIFF "
         "slices), a NIfTI volume (.nii, .nii.gz, .hdr), a DICOM file or a multi-page TIFF");
}

void writeImageStack(const GreyVolume& volume, const std::string& path, StackFormat format) {
  quietLibraries();
  const ByteVolume::Pointer image = toBytes(volume);
  try {
    if (format == StackFormat::Nifti || format == StackFormat::MultiPageTiff) {
      auto writer = itk::ImageFileWriter<ByteVolume>::New();
      if (format == StackFormat::Nifti)
        writer->SetImageIO(itk::NiftiImageIO::New());
      else
        writer->SetImageIO(itk::TIFFImageIO::New());
      writer->SetFileName(path);
      writer->SetInput(image);
      writer->Update();
      return;
    }
    std::error_code ec;
    fs::create_directories(path, ec);
    if (ec)
      throw std::runtime_error(fmt::format("{}: cannot create the folder: {}", path, ec.message()));
    auto writer = itk::ImageSeriesWriter<ByteVolume, ByteSlice>::New();
    writer->SetInput(image);
    if (format == StackFormat::PngSlices) {
      writer->SetImageIO(itk::PNGImageIO::New());
      writer->SetFileNames(sliceNames(path, volume.size[2], "png"));
    } else {
      auto io = itk::GDCMImageIO::New();
      io->KeepOriginalUIDOn();
      writer->SetImageIO(io);
      writer->SetFileNames(sliceNames(path, volume.size[2], "dcm"));
      auto dicts = dicomDictionaries(volume, path);
      itk::ImageSeriesWriter<ByteVolume, ByteSlice>::DictionaryArrayType pointers;
      for (auto& d : dicts) pointers.push_back(&d);
      writer->SetMetaDataDictionaryArray(&pointers);
      writer->Update();
      return;
    }
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    throw std::runtime_error(fmt::format("{}: cannot write the stack: {}", path, firstLine(e)));
  }
}

}  // namespace lbdem::coupling
