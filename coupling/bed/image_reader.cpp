// Reading an image of a section (image_packing.cpp, steps 1-2): the file's bytes, the grey image
// decoded from them and Otsu's level.

#include "image_reader.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "case_config.h"
#include "quiet_stderr.h"

namespace lbdem::coupling::detail {

namespace {

[[noreturn]] void refuse(const std::string& file, const std::string& key,
                         const std::string& message) {
  throw InputError(file, key, message);
}

// Big- or little-endian unsigned integers of n bytes at p.
std::uint64_t readUnsigned(const std::string& b, std::size_t p, int n, bool big) {
  std::uint64_t v = 0;
  for (int k = 0; k < n; ++k) {
    const std::uint64_t byte = static_cast<unsigned char>(b[p + (big ? k : n - 1 - k)]);
    v = (v << 8) | byte;
  }
  return v;
}

std::optional<ImageSize> pngSize(const std::string& b) {
  static const std::string signature("\x89PNG\r\n\x1a\n", 8);
  if (b.size() < 24 || b.compare(0, 8, signature) != 0 || b.compare(12, 4, "IHDR") != 0)
    return std::nullopt;
  return ImageSize{readUnsigned(b, 16, 4, true), readUnsigned(b, 20, 4, true)};
}

// P1-P6: the magic number, then width and height as decimal text, with comments (# to the end
// of the line) and whitespace between.
std::optional<ImageSize> pnmSize(const std::string& b) {
  if (b.size() < 3 || b[0] != 'P' || b[1] < '1' || b[1] > '6') return std::nullopt;
  std::size_t p = 2;
  std::uint64_t v[2] = {0, 0};
  for (auto& x : v) {
    while (p < b.size() && (std::isspace(static_cast<unsigned char>(b[p])) || b[p] == '#')) {
      if (b[p] == '#') {
        while (p < b.size() && b[p] != '\n' && b[p] != '\r') ++p;
      } else {
        ++p;
      }
    }
    const std::size_t start = p;
    while (p < b.size() && std::isdigit(static_cast<unsigned char>(b[p]))) {
      x = std::min<std::uint64_t>(x * 10 + (b[p] - '0'), std::uint64_t{1} << 40);  // saturates
      ++p;
    }
    if (p == start || p == b.size()) return std::nullopt;  // no number, or perhaps cut short
  }
  return ImageSize{v[0], v[1]};
}

// TIFF: the first image file directory's ImageWidth (256) and ImageLength (257), SHORT or LONG.
std::optional<ImageSize> tiffSize(const std::string& b) {
  if (b.size() < 8) return std::nullopt;
  bool big = false;
  if (b.compare(0, 4, std::string("II*\0", 4)) == 0)
    big = false;
  else if (b.compare(0, 4, std::string("MM\0*", 4)) == 0)
    big = true;
  else
    return std::nullopt;
  const std::uint64_t ifd = readUnsigned(b, 4, 4, big);
  if (ifd + 2 > b.size()) return std::nullopt;
  const std::uint64_t n = readUnsigned(b, ifd, 2, big);
  std::optional<std::uint64_t> w, h;
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint64_t e = ifd + 2 + 12 * k;
    if (e + 12 > b.size()) break;
    const std::uint64_t tag = readUnsigned(b, e, 2, big), type = readUnsigned(b, e + 2, 2, big);
    std::optional<std::uint64_t> value;
    if (type == 3) value = readUnsigned(b, e + 8, 2, big);  // SHORT, left-justified
    if (type == 4) value = readUnsigned(b, e + 8, 4, big);  // LONG
    if (tag == 256) w = value;
    if (tag == 257) h = value;
  }
  if (!w || !h) return std::nullopt;
  return ImageSize{*w, *h};
}

// Refuses an image whose header claims more than kMaxImagePixels.
void checkHeader(const std::string& bytes, const std::string& path) {
  const auto size = headerSize(bytes);
  if (!size) return;
  const std::uint64_t w = size->width, h = size->height;
  if (w > 0 && h > kMaxImagePixels / w) {  // w h > the cap, without overflow
    const double pixels = static_cast<double>(w) * static_cast<double>(h);
    refuse(path, "image",
           fmt::format("the header claims {} x {} pixels ({:.6g} megapixels), above the cap of "
                       "{} megapixels",
                       w, h, pixels / 1e6, kMaxImagePixels / 1000000));
  }
}

std::string mebibytes(std::uintmax_t n) { return fmt::format("{:.4g} MiB", n / 1048576.0); }

std::string showBytes(std::uint64_t n) { return fmt::format("{} bytes", n); }

}  // namespace

std::optional<std::string> pngDamage(const ReadAt& readAt, std::uint64_t size) {
  static const std::string signature("\x89PNG\r\n\x1a\n", 8);
  char head[8];
  if (!readAt(0, 8, head) || std::string(head, 8) != signature) return std::nullopt;
  std::uint64_t at = 8;
  std::vector<char> data;
  for (int chunks = 0;; ++chunks) {
    char h[8];
    if (!readAt(at, 8, h))
      return fmt::format("truncated: the PNG ends at byte {} without its IEND chunk", size);
    const std::string b(h, 8);
    const std::uint64_t length = readUnsigned(b, 0, 4, true);
    const std::string type = b.substr(4, 4);
    const bool named = std::all_of(type.begin(), type.end(), [](char c) {
      return std::isalpha(static_cast<unsigned char>(c)) != 0;
    });
    if (!named || length > 0x7fffffffu)
      return fmt::format(
          "damaged PNG: no chunk at byte {} (its type and length are not a "
          "chunk's)",
          at);
    if (at + 12 + length > size)
      return fmt::format(
          "truncated: the PNG's chunk {} at byte {} runs to byte {}, the file "
          "holds {}",
          type, at, at + 12 + length, showBytes(size));
    data.resize(static_cast<std::size_t>(length) + 8);
    if (!readAt(at + 4, data.size(), data.data()))
      return fmt::format("truncated: the file ends inside the PNG's chunk {} at byte {}", type, at);
    const auto crc = static_cast<std::uint64_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(length + 4)));
    const std::string tail(data.data() + 4 + length, 4);
    if (crc != readUnsigned(tail, 0, 4, true))
      return fmt::format("damaged PNG: its chunk {} at byte {} fails its CRC", type, at);
    if (type == "IEND") return std::nullopt;
    at += 12 + length;
  }
}

std::optional<std::string> tiffDamage(const ReadAt& readAt, std::uint64_t size,
                                      std::uint64_t* pages) {
  char h[16];
  if (!readAt(0, 8, h)) return std::nullopt;
  const std::string head(h, 8);
  bool big = false;
  if (head.compare(0, 2, "II") == 0)
    big = false;
  else if (head.compare(0, 2, "MM") == 0)
    big = true;
  else
    return std::nullopt;
  const std::uint64_t version = readUnsigned(head, 2, 2, big);
  if (version != 42 && version != 43) return std::nullopt;
  const bool wide = version == 43;  // BigTIFF: 8-byte offsets and counts
  std::uint64_t ifd = 0;
  if (wide) {
    if (!readAt(0, 16, h)) return fmt::format("truncated: a BigTIFF of {}", showBytes(size));
    ifd = readUnsigned(std::string(h, 16), 8, 8, big);
  } else {
    ifd = readUnsigned(head, 4, 4, big);
  }
  const int offsetBytes = wide ? 8 : 4, countBytes = wide ? 8 : 2, entryBytes = wide ? 20 : 12;
  std::uint64_t page = 0;
  std::vector<std::uint64_t> seen;
  const auto valueSize = [](std::uint64_t type) -> int {
    switch (type) {
      case 3:
        return 2;  // SHORT
      case 4:
      case 13:
        return 4;  // LONG, IFD
      case 16:
      case 18:
        return 8;  // LONG8, IFD8
      default:
        return 0;
    }
  };
  while (ifd != 0) {
    ++page;
    if (pages) *pages = page;
    if (page > 1'000'000) return std::string("damaged TIFF: over a million pages");
    if (std::find(seen.begin(), seen.end(), ifd) != seen.end())
      return fmt::format("damaged TIFF: its directories loop (page {} back at byte {})", page, ifd);
    seen.push_back(ifd);
    char cb[8];
    if (ifd + countBytes > size || !readAt(ifd, static_cast<std::size_t>(countBytes), cb))
      return fmt::format(
          "truncated: the TIFF's page {} has its directory at byte {}, the file "
          "holds {}",
          page, ifd, showBytes(size));
    const std::uint64_t n = readUnsigned(std::string(cb, countBytes), 0, countBytes, big);
    const std::uint64_t end = ifd + countBytes + n * entryBytes + offsetBytes;
    if (n > 100000 || end > size)
      return fmt::format(
          "truncated: the TIFF's page {} has its directory at bytes {} to {}, "
          "the file holds {}",
          page, ifd, end, showBytes(size));
    std::string dir(static_cast<std::size_t>(end - ifd), '\0');
    if (!readAt(ifd, dir.size(), dir.data()))
      return fmt::format("truncated: the file ends inside the TIFF's page {} directory", page);
    // Offsets and byte counts of the strips (273, 279) or tiles (324, 325).
    std::vector<std::uint64_t> offsets, counts;
    for (std::uint64_t e = 0; e < n; ++e) {
      const std::size_t p = static_cast<std::size_t>(countBytes + e * entryBytes);
      const std::uint64_t tag = readUnsigned(dir, p, 2, big);
      if (tag != 273 && tag != 279 && tag != 324 && tag != 325) continue;
      const std::uint64_t type = readUnsigned(dir, p + 2, 2, big);
      const std::uint64_t count = readUnsigned(dir, p + 4, offsetBytes, big);
      const int vs = valueSize(type);
      if (vs == 0 || count > 10'000'000)
        return fmt::format("damaged TIFF: page {}'s tag {} has type {} and {} values", page, tag,
                           type, count);
      std::string values;
      const std::uint64_t bytes = count * static_cast<std::uint64_t>(vs);
      if (bytes <= static_cast<std::uint64_t>(offsetBytes)) {
        values = dir.substr(p + 4 + offsetBytes, offsetBytes);
      } else {
        const std::uint64_t at = readUnsigned(dir, p + 4 + offsetBytes, offsetBytes, big);
        values.assign(static_cast<std::size_t>(bytes), '\0');
        if (at + bytes > size || !readAt(at, values.size(), values.data()))
          return fmt::format(
              "truncated: the TIFF's page {} has its tag {} at bytes {} to {}, "
              "the file holds {}",
              page, tag, at, at + bytes, showBytes(size));
      }
      auto& out = (tag == 273 || tag == 324) ? offsets : counts;
      out.clear();
      for (std::uint64_t k = 0; k < count; ++k)
        out.push_back(readUnsigned(values, static_cast<std::size_t>(k * vs), vs, big));
    }
    for (std::size_t k = 0; k < std::min(offsets.size(), counts.size()); ++k) {
      if (offsets[k] + counts[k] > size)
        return fmt::format(
            "truncated: the TIFF's page {} has image data at bytes {} to {}, the "
            "file holds {}",
            page, offsets[k], offsets[k] + counts[k], showBytes(size));
    }
    ifd = readUnsigned(dir, dir.size() - offsetBytes, offsetBytes, big);
  }
  return std::nullopt;
}

std::optional<std::string> structureDamage(const std::string& bytes) {
  const ReadAt at = [&](std::uint64_t offset, std::size_t n, char* out) {
    if (offset > bytes.size() || n > bytes.size() - offset) return false;
    std::memcpy(out, bytes.data() + offset, n);
    return true;
  };
  if (auto d = pngDamage(at, bytes.size())) return d;
  return tiffDamage(at, bytes.size());
}

std::optional<std::string> fileDamage(const std::string& path, std::uint64_t* tiffPages) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return std::nullopt;
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (in == nullptr) return std::nullopt;
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(in, std::fclose);
  const ReadAt at = [&](std::uint64_t offset, std::size_t n, char* out) {
    if (offset > size || n > size - offset) return false;
    if (fseeko(in, static_cast<off_t>(offset), SEEK_SET) != 0) return false;
    return std::fread(out, 1, n, in) == n;
  };
  if (auto d = pngDamage(at, size)) return d;
  return tiffDamage(at, size, tiffPages);
}

std::optional<ImageSize> headerSize(const std::string& bytes) {
  if (auto s = pngSize(bytes)) return s;
  if (auto s = pnmSize(bytes)) return s;
  return tiffSize(bytes);
}

// The bytes of an image file, read in chunks up to the cap; the header is checked once the
// first chunk is in, before the rest is read.
std::string readImageFile(const std::string& path, std::size_t maxBytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) refuse(path, "image", "cannot be read: no such file");
  if (std::filesystem::is_directory(path, ec))
    refuse(path, "image", "cannot be read: it is a directory");
  const std::string cap = fmt::format("the cap for an image file is {}",
                                      mebibytes(static_cast<std::uintmax_t>(maxBytes)));
  if (std::filesystem::is_regular_file(path, ec)) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > maxBytes)
      refuse(path, "image", fmt::format("the file has {}; {}", mebibytes(size), cap));
  }
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (in == nullptr) refuse(path, "image", fmt::format("cannot be read: {}", std::strerror(errno)));
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(in, std::fclose);
  std::string bytes;
  std::vector<char> chunk(std::size_t{4} << 20);
  bool headerChecked = false;
  for (;;) {
    const std::size_t got = std::fread(chunk.data(), 1, chunk.size(), in);
    if (got > maxBytes - bytes.size())
      refuse(path, "image",
             fmt::format("more than {} read and no end yet; {}",
                         mebibytes(static_cast<std::uintmax_t>(maxBytes)), cap));
    bytes.append(chunk.data(), got);
    if (!headerChecked && got > 0) {
      checkHeader(bytes, path);
      headerChecked = true;
    }
    if (got < chunk.size()) break;
  }
  if (std::ferror(in))
    refuse(path, "image", fmt::format("cannot be read: {}", std::strerror(errno)));
  return bytes;
}

// Grey image in [0, 1] of the full scale (CV_32F), decoded from the bytes of the file `path`.
cv::Mat decodeGrey(const std::string& bytes, const std::string& path) {
  if (bytes.empty()) refuse(path, "image", "cannot be read: the file is empty");
  checkHeader(bytes, path);
  if (const auto damage = structureDamage(bytes))
    refuse(path, "image", fmt::format("cannot be read as an image: {}", *damage));
  const std::string unreadable =
      "cannot be read as an image (PNG, TIFF or PGM expected; is the file complete?)";
  cv::Mat img;
  try {
    const cv::Mat buffer(1, static_cast<int>(std::min<std::size_t>(bytes.size(), INT_MAX)), CV_8U,
                         const_cast<char*>(bytes.data()));
    const QuietStderr quiet;
    img = cv::imdecode(buffer, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception&) {
    // OpenCV's own text (its assertions, its limits) is no message for a user.
    refuse(path, "image", unreadable);
  } catch (const std::bad_alloc&) {
    refuse(path, "image", "cannot be decoded: out of memory");
  }
  if (img.data == nullptr) refuse(path, "image", unreadable);
  if (img.rows == 0 || img.cols == 0) refuse(path, "image", "empty image (no pixels)");
  if (img.total() > kMaxImagePixels) {
    refuse(path, "image",
           fmt::format("{} x {} pixels ({:.6g} megapixels), above the cap of {} megapixels",
                       img.cols, img.rows, img.total() / 1e6, kMaxImagePixels / 1000000));
  }
  if (img.channels() == 3) {
    cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, img, cv::COLOR_BGRA2GRAY);
  } else if (img.channels() != 1) {
    cv::extractChannel(img, img, 0);
  }
  double scale = 1;
  switch (img.depth()) {
    case CV_8U:
      scale = 1.0 / 255;
      break;
    case CV_16U:
      scale = 1.0 / 65535;
      break;
    case CV_32F:
    case CV_64F: {
      if (!cv::checkRange(img))
        refuse(path, "image", "a floating-point image with NaN or infinite grey levels");
      double lo = 0, hi = 0;
      cv::minMaxLoc(img, &lo, &hi);
      if (!(lo >= 0 && hi <= 1)) {
        refuse(path, "image",
               fmt::format("a floating-point image must have its grey levels in [0, 1]; "
                           "this one spans [{}, {}]",
                           lo, hi));
      }
      break;
    }
    default:
      refuse(path, "image",
             "unsupported pixel type: 8 or 16 bit unsigned (or float in [0, 1]) expected");
  }
  cv::Mat grey;
  img.convertTo(grey, CV_32F, scale);
  return grey;
}

// Otsu's level for the solid-bright image s (CV_32F): the middle of the stretch of grey levels
// between Otsu's two classes (on the image stretched to 8 bits).
double otsuLevel(const cv::Mat& s, double lo, double hi) {
  cv::Mat u8, tmp;
  s.convertTo(u8, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  const double t = cv::threshold(u8, tmp, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  int below = -1, above = 256;  // the largest level of the lower class, the smallest of the upper
  for (int j = 0; j < u8.rows; ++j) {
    const uchar* row = u8.ptr<uchar>(j);
    for (int i = 0; i < u8.cols; ++i) {
      const int g = row[i];
      if (g <= t)
        below = std::max(below, g);
      else
        above = std::min(above, g);
    }
  }
  if (below < 0) below = static_cast<int>(t);
  if (above > 255) above = static_cast<int>(t) + 1;
  return lo + 0.5 * (below + above) / 255.0 * (hi - lo);
}

}  // namespace lbdem::coupling::detail
