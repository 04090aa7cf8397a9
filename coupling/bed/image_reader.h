#pragma once
// Reading an image of a section for the image packing (image_packing.cpp, steps 1-2). Internal
// to lbdem_bed: OpenCV stays out of image_packing.h. Errors are InputError (case_config.h)
// naming the image and the key "image".

#include <cstddef>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace lbdem::coupling::detail {

// Caps (docs/column.md, Packings): the bytes read from an image file, checked while reading (a
// device such as /dev/zero has no size), and the pixels of the image, checked from the file's
// header before decoding (the disk finder needs some 40 bytes per pixel).
constexpr std::size_t kMaxImageBytes = std::size_t{512} << 20;  // 512 MiB
constexpr std::uint64_t kMaxImagePixels = 100'000'000;          // 100 megapixels

struct ImageSize {
  std::uint64_t width = 0, height = 0;  // [pixels]
};

// The width and height that the header of a PNG (IHDR chunk), PGM/PPM/PBM (P1-P6 text header)
// or TIFF (the first IFD's ImageWidth and ImageLength, either byte order) file claims; none for
// another format or a header too short to say.
std::optional<ImageSize> headerSize(const std::string& bytes);

// Damage in the structure of a PNG (chunks that run past the end of the file, a chunk failing
// its CRC, no IEND chunk) or a TIFF (an image file directory, or a page's strips or tiles, past
// the end of the file; a loop of directories) file, in words ("truncated: ..."); none for an
// intact file or another format. For a TIFF, pages counts the directories its chain declares
// (a last one past the end included). readAt(offset, n, out) reads n bytes at offset of a file
// of size bytes, false where there are not n.
using ReadAt = std::function<bool(std::uint64_t offset, std::size_t n, char* out)>;
std::optional<std::string> pngDamage(const ReadAt& readAt, std::uint64_t size);
std::optional<std::string> tiffDamage(const ReadAt& readAt, std::uint64_t size,
                                      std::uint64_t* pages = nullptr);
// The same on bytes in memory, and on the file path (which must exist); none for another format.
std::optional<std::string> structureDamage(const std::string& bytes);
std::optional<std::string> fileDamage(const std::string& path, std::uint64_t* tiffPages = nullptr);

// The bytes of the image file path; refuses a missing file, a directory, an unreadable file, a
// file of more than maxBytes (kMaxImageBytes) and, as soon as its header is read, an image of
// more than kMaxImagePixels.
std::string readImageFile(const std::string& path, std::size_t maxBytes = kMaxImageBytes);

// Grey image in [0, 1] of the full scale (CV_32F), decoded from the bytes of the file path
// (which only names it in messages): 8 or 16 bit unsigned, or floating point in [0, 1]; colour
// is converted to grey. Refuses empty bytes, a damaged or truncated PNG or TIFF (structureDamage),
// a header claiming more than kMaxImagePixels (before decoding), what OpenCV cannot decode (one
// line, without OpenCV's text), an image without pixels, an unsupported pixel type, a
// floating-point image with levels outside [0, 1] (or NaN or infinite ones).
cv::Mat decodeGrey(const std::string& bytes, const std::string& path);

// Otsu's level for the solid-bright image s (CV_32F) with levels in [lo, hi], lo < hi: the
// middle of the stretch of grey levels between Otsu's two classes (on the image stretched to
// 8 bits), so that a two-level image splits half-way.
double otsuLevel(const cv::Mat& s, double lo, double hi);

}  // namespace lbdem::coupling::detail
