// A 3D image stack through ITK's readers (image_stack.h). The reader for each kind of stack is
// named here (ITK's IO factories are not registered), so only the formats documented are read.

#include "image_stack.h"

#include <fmt/format.h>
#include <gdcmAttribute.h>
#include <gdcmReader.h>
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
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>

#include "case_config.h"
#include "image_reader.h"
#include "quiet_stderr.h"

namespace lbdem::coupling {

namespace {

namespace fs = std::filesystem;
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

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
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

// The DICOM mark: "DICM" after the 128-byte preamble.
bool hasDicomMark(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char mark[132] = {};
  if (!in.read(mark, sizeof mark)) return false;
  return std::string(mark + 128, 4) == "DICM";
}

bool isDicomFile(const std::string& path) {
  return endsWith(lower(path), ".dcm") || hasDicomMark(path);
}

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

// --- What the files hold, checked before ITK reads them -------------------------------------
// ITK's readers fill what a file lacks with zeros (NIfTI, DICOM), stop at the last page they can
// read (TIFF) or abort the process on a damaged PNG; so the structure of each file is checked
// first, against the sizes its own header declares, without holding its voxels.

// A voxel size [mm] lbdem takes from a header: finite, from 1 nm to 1 m.
constexpr double kMinVoxelMm = 1e-6, kMaxVoxelMm = 1e3;
bool plausibleVoxelMm(double mm) {
  return std::isfinite(mm) && mm >= kMinVoxelMm && mm <= kMaxVoxelMm;
}

std::string showMm(const std::array<double, 3>& mm, int n) {
  std::string s;
  for (int a = 0; a < n; ++a) s += fmt::format("{}{:.6g}", a ? " x " : "", mm[a]);
  return s + " mm";
}

// Bytes of a file, read in sequence: a plain file or a gzip stream (.gz), the latter
// decompressed as it is read (nothing held but the caller's buffer).
class ByteSource {
 public:
  explicit ByteSource(const std::string& path) : path_(path) {
    if (endsWith(lower(path), ".gz")) {
      gz_ = gzopen(path.c_str(), "rb");
      if (gz_ == nullptr) refuse(path, "cannot be opened");
    } else {
      plain_.open(path, std::ios::binary);
      if (!plain_) refuse(path, "cannot be opened");
    }
  }
  ~ByteSource() {
    if (gz_ != nullptr) gzclose(gz_);
  }
  ByteSource(const ByteSource&) = delete;
  ByteSource& operator=(const ByteSource&) = delete;
  // Up to n bytes into buffer; fewer at the end of the data (or where a gzip stream breaks off:
  // broken() says so).
  std::size_t read(char* buffer, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      if (gz_ != nullptr) {
        const unsigned ask = static_cast<unsigned>(std::min<std::size_t>(n - got, 1u << 30));
        const int r = gzread(gz_, buffer + got, ask);
        if (r <= 0) {
          int err = Z_OK;
          gzerror(gz_, &err);
          broken_ = r < 0 || (err != Z_OK && err != Z_STREAM_END);
          break;
        }
        got += static_cast<std::size_t>(r);
      } else {
        plain_.read(buffer + got, static_cast<std::streamsize>(n - got));
        const auto r = static_cast<std::size_t>(plain_.gcount());
        got += r;
        if (r == 0 || !plain_) break;
      }
    }
    return got;
  }
  // Skips up to n bytes; returns how many there were.
  std::uint64_t skip(std::uint64_t n) {
    std::vector<char> chunk(std::size_t{1} << 20);
    std::uint64_t done = 0;
    while (done < n) {
      const std::size_t got = read(chunk.data(), std::min<std::uint64_t>(chunk.size(), n - done));
      done += got;
      if (got == 0) break;
    }
    return done;
  }
  bool broken() const { return broken_; }
  bool compressed() const { return gz_ != nullptr; }

 private:
  std::string path_;
  gzFile gz_ = nullptr;
  std::ifstream plain_;
  bool broken_ = false;
};

template <class T>
T fromBytes(const char* p, bool swap) {
  char b[sizeof(T)];
  std::copy(p, p + sizeof(T), b);
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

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

constexpr int kNiftiFloat32 = 16, kNiftiFloat64 = 64;

// The data file of an Analyze / NIfTI pair: the .img beside the .hdr (or .img.gz).
std::string niftiDataFile(const std::string& path) {
  const std::string l = lower(path);
  if (!endsWith(l, ".hdr")) return path;
  const std::string stem = path.substr(0, path.size() - 4);
  std::error_code ec;
  for (const char* ext : {".img", ".IMG", ".img.gz"})
    if (fs::exists(stem + ext, ec)) return stem + ext;
  refuse(path, fmt::format("its data file {}.img does not exist", stem));
}

NiftiFacts niftiHeader(const std::string& path, ByteSource& in, std::uint64_t& consumed) {
  char h[540] = {};
  const std::size_t got = in.read(h, 348);
  consumed = got;
  if (got < 348)
    refuse(path, fmt::format("cannot be read as NIfTI: not recognized as a NIFTI file ({} "
                             "bytes, shorter than a NIfTI header of 348: truncated?)",
                             got));
  NiftiFacts f;
  const auto size1 = fromBytes<std::int32_t>(h, false);
  const bool two = size1 == 540 || fromBytes<std::int32_t>(h, true) == 540;
  f.swap = !(size1 == 348 || size1 == 540);
  if (fromBytes<std::int32_t>(h, f.swap) != (two ? 540 : 348))
    refuse(path,
           "cannot be read as NIfTI: not recognized as a NIFTI file (its header does not "
           "begin with its size, 348 or 540)");
  std::array<std::int64_t, 8> dim{};
  std::array<double, 8> pixdim{};
  double offset = 0;
  int bitpix = 0;
  if (two) {
    const std::size_t more = in.read(h + 348, 540 - 348);
    consumed += more;
    if (more < 540 - 348)
      refuse(path,
             fmt::format("truncated: {} bytes, shorter than a NIfTI-2 header (540)", consumed));
    f.datatype = fromBytes<std::int16_t>(h + 12, f.swap);
    bitpix = fromBytes<std::int16_t>(h + 14, f.swap);
    for (int a = 0; a < 8; ++a) {
      dim[a] = fromBytes<std::int64_t>(h + 16 + 8 * a, f.swap);
      pixdim[a] = fromBytes<double>(h + 104 + 8 * a, f.swap);
    }
    offset = static_cast<double>(fromBytes<std::int64_t>(h + 168, f.swap));
  } else {
    f.datatype = fromBytes<std::int16_t>(h + 70, f.swap);
    bitpix = fromBytes<std::int16_t>(h + 72, f.swap);
    for (int a = 0; a < 8; ++a) {
      dim[a] = fromBytes<std::int16_t>(h + 40 + 2 * a, f.swap);
      pixdim[a] = fromBytes<float>(h + 76 + 4 * a, f.swap);
    }
    offset = fromBytes<float>(h + 108, f.swap);
  }
  if (dim[0] < 1 || dim[0] > 7)
    refuse(path,
           fmt::format("the header declares {} dimensions (dim[0]); NIfTI has 1 to 7", dim[0]));
  f.dims = static_cast<int>(dim[0]);
  for (int a = 1; a <= f.dims; ++a) {
    if (dim[a] < 1)
      refuse(path, fmt::format("the header declares a size of {} voxels along dimension {}; "
                               "each is at least 1",
                               dim[a], a));
    const auto n = static_cast<std::uint64_t>(dim[a]);
    f.voxels = f.voxels > (std::uint64_t{1} << 62) / n ? (std::uint64_t{1} << 62) : f.voxels * n;
    if (a <= 3) f.size[a - 1] = n;
  }
  if (bitpix <= 0 || bitpix % 8 != 0)
    refuse(path, fmt::format("the header declares {} bits per voxel", bitpix));
  f.bytesPerVoxel = static_cast<std::uint64_t>(bitpix / 8);
  const bool pair = endsWith(lower(path), ".hdr");
  if (!std::isfinite(offset) || offset < 0 || offset > 1e15)
    refuse(path, fmt::format("the header declares its voxels at byte {} (vox_offset)", offset));
  f.voxOffset = pair ? static_cast<std::uint64_t>(offset)
                     : std::max<std::uint64_t>(static_cast<std::uint64_t>(offset), two ? 544 : 352);
  for (int a = 0; a < 3; ++a) f.pixdimMm[a] = a < f.dims ? std::abs(pixdim[a + 1]) : 1.0;
  // The sform, where it is the header's only orientation (a qform, when there is one, is what
  // ITK reads, with pixdim's voxel size): its columns' lengths are a voxel size, which must be
  // pixdim's (ITK refuses the header otherwise, in words of its own).
  const int qformCode =
      two ? fromBytes<std::int32_t>(h + 344, f.swap) : fromBytes<std::int16_t>(h + 252, f.swap);
  const int sformCode =
      two ? fromBytes<std::int32_t>(h + 348, f.swap) : fromBytes<std::int16_t>(h + 254, f.swap);
  const bool nifti = two || std::string(h + 344, 3) == "n+1" || std::string(h + 344, 3) == "ni1";
  if (nifti && sformCode > 0 && qformCode <= 0) {
    std::array<double, 3> columnMm{};
    for (int a = 0; a < 3; ++a) {
      double sum = 0;
      for (int row = 0; row < 3; ++row) {
        const double m = two ? fromBytes<double>(h + 400 + 32 * row + 8 * a, f.swap)
                             : fromBytes<float>(h + 280 + 16 * row + 4 * a, f.swap);
        sum += m * m;
      }
      columnMm[a] = std::sqrt(sum);
    }
    for (int a = 0; a < std::min(3, f.dims); ++a) {
      if (!(std::abs(columnMm[a] - f.pixdimMm[a]) <= 1e-4 * std::max(columnMm[a], f.pixdimMm[a])))
        refuse(path, fmt::format("the header disagrees with itself: its sform gives a voxel size "
                                 "of {}, its pixdim {} (give the header one voxel size, or a "
                                 "qform)",
                                 showMm(columnMm, std::min(3, f.dims)),
                                 showMm(f.pixdimMm, std::min(3, f.dims))));
    }
  }
  return f;
}

// The NIfTI file at path (its .img for a .hdr) holds all the voxels its header declares, and
// floating-point voxels are finite; streamed, nothing held. Returns the header's facts.
NiftiFacts checkNifti(const std::string& path, std::uint64_t maxVoxels) {
  std::uint64_t consumed = 0;
  NiftiFacts f;
  {
    ByteSource header(path);
    f = niftiHeader(path, header, consumed);
  }
  const std::array<std::uint64_t, 3>& size = f.size;
  for (auto n : size)
    if (n > maxVoxels)
      refuse(path, fmt::format("{} x {} x {} voxels, over the {} voxels lbdem reads (crop or "
                               "bin the stack)",
                               size[0], size[1], size[2], maxVoxels));
  if (f.voxels > maxVoxels)
    refuse(path, fmt::format("{} voxels, over the {} voxels lbdem reads (crop or bin the stack)",
                             f.voxels, maxVoxels));
  const std::string dataFile = niftiDataFile(path);
  ByteSource in(dataFile);
  const std::uint64_t upTo = in.skip(f.voxOffset);  // from the file's first byte
  const std::uint64_t want = f.voxels * f.bytesPerVoxel;
  std::uint64_t held = 0;
  const bool floating = f.datatype == kNiftiFloat32 || f.datatype == kNiftiFloat64;
  std::vector<char> chunk(std::size_t{1} << 20);
  if (upTo == f.voxOffset) {
    while (held < want) {
      const std::size_t ask = static_cast<std::size_t>(
          std::min<std::uint64_t>(chunk.size() - chunk.size() % 8, want - held));
      const std::size_t got = in.read(chunk.data(), ask);
      if (floating) {
        const std::size_t b = static_cast<std::size_t>(f.bytesPerVoxel);
        for (std::size_t q = 0; q + b <= got; q += b) {
          const double x = b == 4 ? fromBytes<float>(chunk.data() + q, f.swap)
                                  : fromBytes<double>(chunk.data() + q, f.swap);
          if (!std::isfinite(x)) {
            const std::uint64_t v = (held + q) / b;
            refuse(dataFile,
                   fmt::format("floating-point levels must lie in [0, 1]; found {} at voxel "
                               "({}, {}, {}) (rescale the stack, or save it as integers)",
                               x, v % size[0], v / size[0] % size[1], v / (size[0] * size[1])));
          }
        }
      }
      held += got;
      if (got < ask) break;
    }
  }
  if (held < want) {
    const std::string where = in.compressed() ? "its decompressed data holds" : "the file holds";
    refuse(dataFile, fmt::format("truncated: the header declares {} bytes of voxels ({} voxels "
                                 "x {} B from byte {}), {} {}{}",
                                 want, f.voxels, f.bytesPerVoxel, f.voxOffset, where, held,
                                 in.broken() ? " (the compressed stream breaks off)" : ""));
  }
  return f;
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

// The header's voxel size [mm] (the first three axes), and the one ITK made of it: where either
// is no voxel size (0, negative, NaN, infinite, under 1 nm or over 1 m), the stack states none
// (spacing 0, and why in spacingIssue): packing.pixel_size must give it.
void checkSpacing(GreyVolume& v, const std::array<double, 3>& headerMm, const std::string& what) {
  std::array<double, 3> itkMm{};
  for (int a = 0; a < 3; ++a) itkMm[a] = v.spacing[a] * 1e3;
  const auto bad = [](const std::array<double, 3>& mm) {
    return !std::all_of(mm.begin(), mm.end(), plausibleVoxelMm);
  };
  const std::array<double, 3>& shown = bad(headerMm) ? headerMm : itkMm;
  if (!bad(headerMm) && !bad(itkMm)) return;
  v.spacingIssue = fmt::format("{} {}, which is no voxel size (each from {:g} to {:g} mm)", what,
                               showMm(shown, 3), kMinVoxelMm, kMaxVoxelMm);
  v.spacing = {0, 0, 0};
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

// --- DICOM slices, checked with GDCM before ITK reads them ----------------------------------

struct DicomFacts {
  std::optional<std::array<double, 3>> position;      // (0020,0032) [mm]
  std::optional<std::array<double, 6>> orientation;   // (0020,0037)
  std::optional<std::array<double, 2>> pixelSpacing;  // (0028,0030): rows, then columns [mm]
  std::string pixelSpacingText;
};

// The numbers of a DICOM decimal-string value "a\b\c".
std::vector<double> dicomNumbers(const std::string& text) {
  std::vector<double> out;
  std::size_t p = 0;
  while (p <= text.size()) {
    const std::size_t q = std::min(text.find('\\', p), text.size());
    std::string item = text.substr(p, q - p);
    item.erase(std::remove_if(
                   item.begin(), item.end(),
                   [](char c) { return std::isspace(static_cast<unsigned char>(c)) || c == '\0'; }),
               item.end());
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    out.push_back(!item.empty() && end && *end == '\0' ? v
                                                       : std::numeric_limits<double>::quiet_NaN());
    p = q + 1;
  }
  return out;
}

std::string dicomText(const gdcm::DataSet& ds, std::uint16_t group, std::uint16_t element) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  if (bv == nullptr) return {};
  return std::string(bv->GetPointer(), bv->GetLength());
}

std::uint64_t dicomUnsigned(const gdcm::DataSet& ds, std::uint16_t group, std::uint16_t element,
                            std::uint64_t fallback) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return fallback;
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  if (bv == nullptr || bv->GetLength() < 2) return fallback;
  std::uint16_t v = 0;
  std::memcpy(&v, bv->GetPointer(), 2);  // US, little endian (GDCM keeps the file's bytes)
  return v;
}

// The bytes a DICOM file holds of its pixel data of declared length vl: after the element
// (7FE0,0010) whose header declares vl, to the end of the file; vl where no such element is
// found (another byte order: GDCM's own reading stands).
std::uint64_t pixelBytesHeld(const std::string& file, std::uint64_t vl) {
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string tag("\xE0\x7F\x10\x00", 4);
  const auto u32 = [&](std::size_t p) {
    std::uint64_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[p + k]);
    return v;
  };
  for (std::size_t p = b.find(tag); p != std::string::npos; p = b.find(tag, p + 1)) {
    if (p + 12 <= b.size() && (b.compare(p + 4, 2, "OB") == 0 || b.compare(p + 4, 2, "OW") == 0) &&
        b[p + 6] == 0 && b[p + 7] == 0 && u32(p + 8) == vl)
      return b.size() - (p + 12);
    if (p + 8 <= b.size() && u32(p + 4) == vl) return b.size() - (p + 8);
  }
  return vl;
}

// Refuses a DICOM file GDCM cannot read to its end, without pixel data, or with fewer bytes of
// pixel data than its rows, columns, samples, bits and frames declare; returns what the checks
// below need.
DicomFacts checkDicomFile(const std::string& file) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  bool read = false;
  {
    const QuietStderr quiet;
    read = reader.Read();
  }
  if (!read)
    refuse(file, "cannot be read as DICOM: damaged or truncated (GDCM cannot read it to its end)");
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::Tag pixelData(0x7fe0, 0x0010);
  if (!ds.FindDataElement(pixelData) || ds.GetDataElement(pixelData).IsEmpty())
    refuse(file, "a DICOM file without pixel data (7FE0,0010): no slice of the series");
  const gdcm::DataElement& de = ds.GetDataElement(pixelData);
  if (de.GetSequenceOfFragments() == nullptr) {  // native, uncompressed pixel data
    const gdcm::ByteValue* bv = de.GetByteValue();
    const std::uint64_t rows = dicomUnsigned(ds, 0x0028, 0x0010, 0);
    const std::uint64_t cols = dicomUnsigned(ds, 0x0028, 0x0011, 0);
    const std::uint64_t samples = dicomUnsigned(ds, 0x0028, 0x0002, 1);
    const std::uint64_t bits = dicomUnsigned(ds, 0x0028, 0x0100, 8);
    const std::vector<double> frames = dicomNumbers(dicomText(ds, 0x0028, 0x0008));
    const std::uint64_t nf =
        frames.size() == 1 && frames[0] >= 1 ? static_cast<std::uint64_t>(frames[0]) : 1;
    const std::uint64_t want = rows * cols * samples * nf * bits / 8;
    std::uint64_t held = bv ? static_cast<std::uint64_t>(bv->GetLength()) : 0;
    // GDCM keeps the declared length of a value the file breaks off in: the bytes the file
    // holds after the pixel data's element header count (little endian, explicit or implicit).
    held = std::min(held, pixelBytesHeld(file, held));
    if (held < want)
      refuse(file, fmt::format("truncated: its header declares {} bytes of pixel data ({} x {} "
                               "of {} bits, {} frame(s)), the file holds {}",
                               want, cols, rows, bits, nf, held));
  }
  DicomFacts f;
  const std::vector<double> pos = dicomNumbers(dicomText(ds, 0x0020, 0x0032));
  if (pos.size() == 3 &&
      std::all_of(pos.begin(), pos.end(), [](double x) { return std::isfinite(x); }))
    f.position = std::array<double, 3>{pos[0], pos[1], pos[2]};
  const std::vector<double> dir = dicomNumbers(dicomText(ds, 0x0020, 0x0037));
  if (dir.size() == 6 &&
      std::all_of(dir.begin(), dir.end(), [](double x) { return std::isfinite(x); }))
    f.orientation = std::array<double, 6>{dir[0], dir[1], dir[2], dir[3], dir[4], dir[5]};
  f.pixelSpacingText = dicomText(ds, 0x0028, 0x0030);
  while (!f.pixelSpacingText.empty() &&
         (f.pixelSpacingText.back() == ' ' || f.pixelSpacingText.back() == '\0'))
    f.pixelSpacingText.pop_back();
  const std::vector<double> ps = dicomNumbers(f.pixelSpacingText);
  if (!f.pixelSpacingText.empty())
    f.pixelSpacing =
        std::array<double, 2>{ps.empty() ? std::numeric_limits<double>::quiet_NaN() : ps[0],
                              ps.size() < 2 ? std::numeric_limits<double>::quiet_NaN() : ps[1]};
  return f;
}

// The slices of a series (in the order GDCM sorted them) at distinct, evenly spaced positions
// along their normal, where every slice states its position and orientation; returns the gap
// [mm] (0 where unknown).
double checkDicomPositions(const std::string& folder, const std::vector<std::string>& files,
                           const std::vector<DicomFacts>& facts) {
  for (const auto& f : facts)
    if (!f.position || !f.orientation) return 0;
  const auto& o = *facts.front().orientation;
  const std::array<double, 3> normal{o[1] * o[5] - o[2] * o[4], o[2] * o[3] - o[0] * o[5],
                                     o[0] * o[4] - o[1] * o[3]};
  std::vector<double> along;
  for (const auto& f : facts) {
    const auto& p = *f.position;
    along.push_back(p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2]);
  }
  std::vector<std::size_t> order(files.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return along[a] < along[b]; });
  const double span = along[order.back()] - along[order.front()];
  const double gap = span / static_cast<double>(files.size() - 1);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const double d = along[order[k]] - along[order[k - 1]];
    const std::string a = fs::path(files[order[k - 1]]).filename().string();
    const std::string b = fs::path(files[order[k]]).filename().string();
    if (!(d > 1e-6 * std::max(1.0, std::abs(gap))))
      refuse(folder, fmt::format("its slices {} and {} lie at one position ({:.6g} mm along the "
                                 "slices' normal): a series has each slice at its own position",
                                 a, b, along[order[k]]));
    if (std::abs(d - gap) > 0.05 * gap)
      refuse(folder, fmt::format("its slices are not evenly spaced: {:.6g} mm between {} and {}, "
                                 "{:.6g} mm on average (a slice missing?)",
                                 d, a, b, gap));
  }
  return gap;
}

// Every DICOM file of the folder belongs to the series (GDCM leaves out a file it cannot read
// or one without pixel data: refused, naming it), and each one is checked.
std::vector<DicomFacts> checkDicomSeries(const std::string& folder,
                                         const std::vector<std::string>& names,
                                         const std::vector<std::string>& files) {
  std::vector<std::string> inSeries;
  for (const auto& f : files) inSeries.push_back(fs::weakly_canonical(f).string());
  for (const auto& n : names) {
    // A DICOMDIR indexes the files of a medium; it holds no image.
    if (!isDicomFile(n) || lower(fs::path(n).filename().string()) == "dicomdir") continue;
    const std::string c = fs::weakly_canonical(n).string();
    if (std::find(inSeries.begin(), inSeries.end(), c) != inSeries.end()) continue;
    checkDicomFile(n);  // refuses what GDCM cannot read
    refuse(n, fmt::format("a DICOM file of the folder {} left out of its series (no image "
                          "position or series of its own?)",
                          folder));
  }
  std::vector<DicomFacts> facts;
  for (const auto& f : files) facts.push_back(checkDicomFile(f));
  return facts;
}

// The voxel size a DICOM header states [mm]: its PixelSpacing (rows, then columns) for x and y,
// the slice gap (or ITK's) for z.
void checkDicomSpacing(GreyVolume& v, const std::string& file, const DicomFacts& f, double gapMm) {
  std::array<double, 3> mm{v.spacing[0] * 1e3, v.spacing[1] * 1e3, v.spacing[2] * 1e3};
  if (f.pixelSpacing) {
    mm[0] = (*f.pixelSpacing)[1];
    mm[1] = (*f.pixelSpacing)[0];
  }
  if (gapMm > 0) mm[2] = gapMm;
  checkSpacing(v, mm,
               fmt::format("the DICOM header of {} states a voxel size (PixelSpacing \"{}\", and "
                           "the slice gap) of",
                           fs::path(file).filename().string(), f.pixelSpacingText));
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
