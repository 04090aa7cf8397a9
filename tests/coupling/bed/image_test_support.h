#pragma once
// What the image-packing tests share: known packings and their renders, comparison of found disks
// with the truth, options, refusals, and image headers written byte by byte.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "case_config.h"
#include "image_packing.h"
#include "particle_file.h"

namespace image_test {

using namespace lbdem::coupling;
namespace fs = std::filesystem;

inline constexpr double kPixel = 3e-4;  // [m]
inline constexpr int kWidth = 360, kHeight = 280;

// A fresh folder under the system's temporary one, removed at the end.
class TempDir {
 public:
  TempDir() {
    static int count = 0;
    path_ = fs::temp_directory_path() /
            ("lbdem_image_packing_" + std::to_string(::getpid()) + "_" + std::to_string(++count));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

struct Known {
  std::vector<Particle> disks;  // SI
  int contacts = 0, gaps = 0;   // disks placed in contact with an earlier one, 1 px from one
};

// Random sequential placement of non-overlapping disks, radii 8-20 px, inside the image (margin
// px from its edges): one attempt in freeEvery is placed anywhere, the others touch an earlier
// disk, alternately across a 1 px gap and in contact (gap 0); every disk keeps spacing px or
// more from all the others.
inline Known generate(unsigned seed, std::size_t maxDisks, int attempts, int freeEvery,
                      double spacing, double margin) {
  struct D {
    double u, v, r;
  };
  std::vector<D> d;
  Known k;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  for (int attempt = 0; attempt < attempts && d.size() < maxDisks; ++attempt) {
    const double r = 8 + 12 * uni(rng);
    const bool free = d.empty() || attempt % freeEvery == 0;
    const bool contact = attempt % 2 == 0;
    D c{};
    int parent = -1;
    if (free) {
      c = {margin + r + uni(rng) * (kWidth - 2 * (r + margin)),
           margin + r + uni(rng) * (kHeight - 2 * (r + margin)), r};
    } else {
      parent = static_cast<int>(uni(rng) * d.size());
      const double gap = contact ? 0.0 : 1.0, a = 2 * M_PI * uni(rng);
      const double dist = d[parent].r + r + gap;
      c = {d[parent].u + dist * std::cos(a), d[parent].v + dist * std::sin(a), r};
    }
    if (c.u - r < margin || c.u + r > kWidth - margin || c.v - r < margin ||
        c.v + r > kHeight - margin)
      continue;
    bool ok = true;
    for (int j = 0; j < static_cast<int>(d.size()) && ok; ++j)
      if (j != parent && std::hypot(c.u - d[j].u, c.v - d[j].v) - c.r - d[j].r < spacing)
        ok = false;
    if (!ok) continue;
    d.push_back(c);
    if (!free) ++(contact ? k.contacts : k.gaps);
  }
  long id = 0;
  for (const auto& c : d) {
    Particle p;
    p.id = ++id;
    p.x = c.u * kPixel;
    p.y = (kHeight - c.v) * kPixel;
    p.radius = c.r * kPixel;
    k.disks.push_back(p);
  }
  return k;
}

// 30 disks, a third placed freely, a third across 1 px gaps, a third in contact; 3 px or more
// from all the others: solid fraction 0.18.
inline const Known& knownPacking() {
  static const Known known = generate(20240611, 30, 20000, 3, 3, 3);
  return known;
}

// A dense bed: some 150 disks, mostly in contact or 1 px apart, solid fraction 0.64 (the
// paper's beds have porosities of 35 % and more).
inline const Known& densePacking() {
  static const Known known = generate(99, 1000, 40000, 10, 0, 1);
  return known;
}

struct Errors {
  double meanCentre = 0, maxCentre = 0, meanRadius = 0, maxRadius = 0;  // [px]
};

// Matches every known disk (or sphere) to its nearest found one (by centre), expects the matching
// to be one to one, and gives the errors in pixels (voxels) of size `pixel`.
inline Errors compare(const std::vector<Particle>& truth, const ImagePacking& found,
                      const std::string& what, double pixel = kPixel, const char* unit = "px") {
  Errors e;
  EXPECT_EQ(found.particles.size(), truth.size()) << what;
  std::vector<int> used(found.particles.size(), 0);
  for (const auto& t : truth) {
    int best = -1;
    double bestDist = 1e300;
    for (std::size_t k = 0; k < found.particles.size(); ++k) {
      const Particle& f = found.particles[k];
      const double dist = std::sqrt((f.x - t.x) * (f.x - t.x) + (f.y - t.y) * (f.y - t.y) +
                                    (f.z - t.z) * (f.z - t.z));
      if (dist < bestDist) {
        bestDist = dist;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) {
      ADD_FAILURE() << what << ": nothing found";
      return e;
    }
    ++used[best];
    const double ec = bestDist / pixel,
                 er = std::abs(found.particles[best].radius - t.radius) / pixel;
    e.meanCentre += ec / truth.size();
    e.meanRadius += er / truth.size();
    e.maxCentre = std::max(e.maxCentre, ec);
    e.maxRadius = std::max(e.maxRadius, er);
  }
  for (std::size_t k = 0; k < used.size(); ++k)
    EXPECT_EQ(used[k], 1) << what << ": found disk " << found.particles[k].id << " matches "
                          << used[k] << " known disks";
  std::printf(
      "[%s] %zu of %zu particles, threshold %.4f, solid fraction %.4f, %.1f %% of the solid in "
      "particles; centre error mean %.3f max %.3f %s, radius error mean %.3f max %.3f %s\n",
      what.c_str(), found.particles.size(), truth.size(), found.threshold, found.solidFraction,
      100 * found.diskCoverage, e.meanCentre, e.maxCentre, unit, e.meanRadius, e.maxRadius, unit);
  return e;
}

inline double trueSolidFraction(const std::vector<Particle>& disks) {
  double a = 0;
  for (const auto& p : disks) a += M_PI * p.radius * p.radius;
  return a / (kWidth * kPixel * kHeight * kPixel);
}

inline ImagePackingOptions optionsFor(const std::string& path) {
  ImagePackingOptions o;
  o.image = path;
  o.pixelSize = kPixel;
  return o;
}

// The image in [0, 1] (CV_32F) from an 8-bit file.
inline cv::Mat readUnit(const std::string& path) {
  const cv::Mat u8 = cv::imread(path, cv::IMREAD_GRAYSCALE);
  cv::Mat f;
  u8.convertTo(f, CV_32F, 1.0 / 255);
  return f;
}

// Gaussian blur (sigma 1.5 px) and Gaussian noise (sigma 10 % of the range, by default), 8 bit.
inline void blurAndNoise(const std::string& in, const std::string& out, double sigma = 0.1,
                         std::uint64_t seed = 77) {
  cv::Mat f = readUnit(in), blurred, noise(f.rows, f.cols, CV_32F), u8;
  cv::GaussianBlur(f, blurred, cv::Size(0, 0), 1.5, 1.5, cv::BORDER_REFLECT);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat(blurred + noise).convertTo(u8, CV_8U, 255.0);  // saturates to [0, 255]
  ASSERT_TRUE(cv::imwrite(out, u8));
}

inline void expectRefusal(const ImagePackingOptions& o, const std::string& fragment) {
  try {
    packingFromImage(o);
    ADD_FAILURE() << o.image << ": accepted, expected a refusal containing '" << fragment << "'";
  } catch (const InputError& e) {
    const std::string m = e.what();
    std::printf("refused: %s\n", m.c_str());
    EXPECT_EQ(m.rfind(o.image + ": ", 0), 0u) << m;
    EXPECT_EQ(e.file(), o.image);
    EXPECT_NE(m.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << m;
  }
}

// CRC-32 of ISO 3309 (PNG's chunk check).
inline std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

// n-byte unsigned integer, big- or little-endian.
inline std::string integer(std::uint32_t v, int n, bool big) {
  std::string out(n, '\0');
  for (int k = 0; k < n; ++k) out[big ? n - 1 - k : k] = static_cast<char>((v >> (8 * k)) & 0xff);
  return out;
}

// A PNG of only its signature and an IHDR chunk (with a valid CRC) claiming w x h 8-bit grey
// pixels: no pixel data.
inline std::string pngHeader(std::uint32_t w, std::uint32_t h) {
  const std::string ihdr =
      "IHDR" + integer(w, 4, true) + integer(h, 4, true) + std::string("\x08\0\0\0\0", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + integer(13, 4, true) + ihdr +
         integer(crc32(ihdr), 4, true);
}

// A TIFF header and a first IFD claiming w x h pixels (ImageWidth, ImageLength of the given
// type: 3 SHORT, 4 LONG; 8 bits per sample), in either byte order: no pixel data.
inline std::string tiffHeader(std::uint32_t w, std::uint32_t h, bool big, int type) {
  std::string t = big ? std::string("MM\0*", 4) : std::string("II*\0", 4);
  t += integer(8, 4, big) + integer(3, 2, big);
  auto entry = [&](std::uint32_t tag, std::uint32_t value, int ty) {
    t += integer(tag, 2, big) + integer(ty, 2, big) + integer(1, 4, big);
    t += ty == 3 ? integer(value, 2, big) + std::string(2, '\0') : integer(value, 4, big);
  };
  entry(256, w, type);
  entry(257, h, type);
  entry(258, 8, 3);
  return t + integer(0, 4, big);
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  ASSERT_TRUE(out.good()) << path;
}

}  // namespace image_test
