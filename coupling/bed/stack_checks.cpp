// The integrity checks of a 3D image stack's files (stack_checks.h): a NIfTI file's header and
// voxels, streamed (gzip too); a DICOM slice's pixel data and a series' slice positions, through
// GDCM; and the voxel size a header states. Nothing here reads the stack itself (image_stack.cpp).

#include "stack_checks.h"

#include <fmt/format.h>
#include <gdcmReader.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "case_config.h"
#include "quiet_stderr.h"

namespace lbdem::coupling::detail {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void refuse(const std::string& path, const std::string& message) {
  throw InputError(path, "image", message);
}

}  // namespace

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

namespace {

// The DICOM mark: "DICM" after the 128-byte preamble.
bool hasDicomMark(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char mark[132] = {};
  if (!in.read(mark, sizeof mark)) return false;
  return std::string(mark + 128, 4) == "DICM";
}

}  // namespace

bool isDicomFile(const std::string& path) {
  return endsWith(lower(path), ".dcm") || hasDicomMark(path);
}

// --- What the files hold, checked before ITK reads them -------------------------------------
// ITK's readers fill what a file lacks with zeros (NIfTI, DICOM), stop at the last page they can
// read (TIFF) or abort the process on a damaged PNG; so the structure of each file is checked
// first, against the sizes its own header declares, without holding its voxels.

namespace {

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

}  // namespace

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

// --- DICOM slices, checked with GDCM before ITK reads them ----------------------------------

namespace {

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

}  // namespace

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

}  // namespace lbdem::coupling::detail
