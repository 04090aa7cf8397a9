// Disks from an image of a section: known packings rendered by renderPacking (clean, blurred and
// noisy, dark solid, 16 bit, binary) come back disk for disk; bad input is refused with the
// image's path in the message. Each check prints its measured errors in pixels.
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

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

constexpr double kPixel = 3e-4;  // [m]
constexpr int kWidth = 360, kHeight = 280;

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
Known generate(unsigned seed, std::size_t maxDisks, int attempts, int freeEvery, double spacing,
               double margin) {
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
const Known& knownPacking() {
  static const Known known = generate(20240611, 30, 20000, 3, 3, 3);
  return known;
}

// A dense bed: some 150 disks, mostly in contact or 1 px apart, solid fraction 0.64 (the
// paper's beds have porosities of 35 % and more).
const Known& densePacking() {
  static const Known known = generate(99, 1000, 40000, 10, 0, 1);
  return known;
}

struct Errors {
  double meanCentre = 0, maxCentre = 0, meanRadius = 0, maxRadius = 0;  // [px]
};

// Matches every known disk to its nearest found one (by centre), expects the matching to be
// one to one, and gives the errors in pixels.
Errors compare(const std::vector<Particle>& truth, const ImagePacking& found,
               const std::string& what, double pixel = kPixel) {
  Errors e;
  EXPECT_EQ(found.particles.size(), truth.size()) << what;
  std::vector<int> used(found.particles.size(), 0);
  for (const auto& t : truth) {
    int best = -1;
    double bestDist = 1e300;
    for (std::size_t k = 0; k < found.particles.size(); ++k) {
      const double dist = std::hypot(found.particles[k].x - t.x, found.particles[k].y - t.y);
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
      "[%s] %zu of %zu disks, threshold %.4f, solid fraction %.4f; centre error mean %.3f max %.3f "
      "px, "
      "radius error mean %.3f max %.3f px\n",
      what.c_str(), found.particles.size(), truth.size(), found.threshold, found.solidFraction,
      e.meanCentre, e.maxCentre, e.meanRadius, e.maxRadius);
  return e;
}

double trueSolidFraction(const std::vector<Particle>& disks) {
  double a = 0;
  for (const auto& p : disks) a += M_PI * p.radius * p.radius;
  return a / (kWidth * kPixel * kHeight * kPixel);
}

ImagePackingOptions optionsFor(const std::string& path) {
  ImagePackingOptions o;
  o.image = path;
  o.pixelSize = kPixel;
  return o;
}

// The image in [0, 1] (CV_32F) from an 8-bit file.
cv::Mat readUnit(const std::string& path) {
  const cv::Mat u8 = cv::imread(path, cv::IMREAD_GRAYSCALE);
  cv::Mat f;
  u8.convertTo(f, CV_32F, 1.0 / 255);
  return f;
}

// Gaussian blur (sigma 1.5 px) and Gaussian noise (sigma 10 % of the range, by default), 8 bit.
void blurAndNoise(const std::string& in, const std::string& out, double sigma = 0.1,
                  std::uint64_t seed = 77) {
  cv::Mat f = readUnit(in), blurred, noise(f.rows, f.cols, CV_32F), u8;
  cv::GaussianBlur(f, blurred, cv::Size(0, 0), 1.5, 1.5, cv::BORDER_REFLECT);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat(blurred + noise).convertTo(u8, CV_8U, 255.0);  // saturates to [0, 255]
  ASSERT_TRUE(cv::imwrite(out, u8));
}

void expectRefusal(const ImagePackingOptions& o, const std::string& fragment) {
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
std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

// n-byte unsigned integer, big- or little-endian.
std::string integer(std::uint32_t v, int n, bool big) {
  std::string out(n, '\0');
  for (int k = 0; k < n; ++k) out[big ? n - 1 - k : k] = static_cast<char>((v >> (8 * k)) & 0xff);
  return out;
}

// A PNG of only its signature and an IHDR chunk (with a valid CRC) claiming w x h 8-bit grey
// pixels: no pixel data.
std::string pngHeader(std::uint32_t w, std::uint32_t h) {
  const std::string ihdr =
      "IHDR" + integer(w, 4, true) + integer(h, 4, true) + std::string("\x08\0\0\0\0", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + integer(13, 4, true) + ihdr +
         integer(crc32(ihdr), 4, true);
}

// A TIFF header and a first IFD claiming w x h pixels (ImageWidth, ImageLength of the given
// type: 3 SHORT, 4 LONG; 8 bits per sample), in either byte order: no pixel data.
std::string tiffHeader(std::uint32_t w, std::uint32_t h, bool big, int type) {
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

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  ASSERT_TRUE(out.good()) << path;
}

}  // namespace

TEST(ImagePacking, KnownPackingsAreTheGeneratorsChoice) {
  const Known& k = knownPacking();
  std::printf("known packing: %zu disks, %d in contact, %d across 1 px gaps, solid fraction %.3f\n",
              k.disks.size(), k.contacts, k.gaps, trueSolidFraction(k.disks));
  ASSERT_EQ(k.disks.size(), 30u);
  EXPECT_GE(k.contacts, 5);
  EXPECT_GE(k.gaps, 5);
  const Known& dense = densePacking();
  std::printf("dense packing: %zu disks, %d in contact, %d across 1 px gaps, solid fraction %.3f\n",
              dense.disks.size(), dense.contacts, dense.gaps, trueSolidFraction(dense.disks));
  EXPECT_GE(dense.disks.size(), 120u);
  EXPECT_GT(trueSolidFraction(dense.disks), 0.55);
}

// Rendered with antialiasing, 8-bit PNG. Tolerances: half a pixel, the quantisation step of a
// binarised image (a boundary known to the pixel puts the centre and radius within half a pixel
// of the truth); the sub-pixel boundary fit does much better on a clean image.
TEST(ImagePacking, CleanRenderedPackingComesBack) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string png = dir.file("packing.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, png);
  const ImagePacking found = packingFromImage(optionsFor(png));
  EXPECT_EQ(found.width, kWidth);
  EXPECT_EQ(found.height, kHeight);
  const Errors e = compare(k.disks, found, "clean PNG, Otsu");
  EXPECT_LT(e.maxCentre, 0.5);
  EXPECT_LT(e.maxRadius, 0.5);
  EXPECT_NEAR(found.threshold, 0.5, 0.05);
  EXPECT_NEAR(found.solidFraction, trueSolidFraction(k.disks), 0.005);
  for (std::size_t i = 0; i < found.particles.size(); ++i) {
    EXPECT_EQ(found.particles[i].id, static_cast<long>(i + 1));
    EXPECT_FALSE(found.particles[i].ghost);
    EXPECT_EQ(found.particles[i].vx, 0.0);
  }
  // y up: the known disk nearest the top of the image comes back with a large y.
  const auto top =
      *std::max_element(k.disks.begin(), k.disks.end(),
                        [](const Particle& a, const Particle& b) { return a.y < b.y; });
  const auto near = *std::min_element(
      found.particles.begin(), found.particles.end(), [&](const Particle& a, const Particle& b) {
        return std::hypot(a.x - top.x, a.y - top.y) < std::hypot(b.x - top.x, b.y - top.y);
      });
  std::printf("topmost disk: y = %.5f m, found y = %.5f m (image height %.5f m)\n", top.y, near.y,
              kHeight * kPixel);
  EXPECT_GT(near.y, 0.6 * kHeight * kPixel);
  EXPECT_NEAR(near.y, top.y, 0.5 * kPixel);
  EXPECT_NEAR(near.x, top.x, 0.5 * kPixel);

  // What lbdem does with it: a particle file that reads back the same.
  const std::string csv = dir.file("packing.csv");
  writeParticleFile(csv, found.particles);
  const auto back = readParticleFile(csv);
  ASSERT_EQ(back.size(), found.particles.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].id, found.particles[i].id);
    EXPECT_NEAR(back[i].x, found.particles[i].x, 1e-9);
    EXPECT_NEAR(back[i].radius, found.particles[i].radius, 1e-9);
  }
}

// Blurred (Gaussian, sigma 1.5 px) and noisy (Gaussian, sigma 10 % of the range): the blur
// closes the 1 px gaps and the noise roughens the boundary; one pixel is the bound.
TEST(ImagePacking, BlurredNoisyPackingComesBack) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string clean = dir.file("clean.png"), noisy = dir.file("noisy.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, clean);
  blurAndNoise(clean, noisy);
  const ImagePacking found = packingFromImage(optionsFor(noisy));
  const Errors e = compare(k.disks, found, "blurred + noisy PNG, Otsu");
  EXPECT_LT(e.maxCentre, 1.0);
  EXPECT_LT(e.maxRadius, 1.0);
}

TEST(ImagePacking, DarkSolid) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string png = dir.file("dark.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, true, png);
  auto o = optionsFor(png);
  o.solidIsDark = true;
  const ImagePacking found = packingFromImage(o);
  const Errors e = compare(k.disks, found, "dark solid PNG, Otsu");
  EXPECT_LT(e.maxCentre, 0.5);
  EXPECT_LT(e.maxRadius, 0.5);
  EXPECT_NEAR(found.solidFraction, trueSolidFraction(k.disks), 0.005);
  // The default (bright particles) on that image takes the pore space for solid: not the disks.
  o.solidIsDark = false;
  try {
    const ImagePacking wrong = packingFromImage(o);
    EXPECT_NEAR(wrong.solidFraction, 1 - found.solidFraction, 1e-9);
  } catch (const InputError&) {
  }
}

// 16-bit PGM using only grey levels 1000-4000 of 65535 (Otsu on the stretched image), and a
// 16-bit TIFF of the dark solid over the full range with a given threshold.
TEST(ImagePacking, SixteenBitPgmAndTiff) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string png = dir.file("packing.png"), pgm = dir.file("packing.pgm"),
                    tif = dir.file("dark.tif");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, png);
  const cv::Mat f = readUnit(png);
  cv::Mat narrow, full;
  f.convertTo(narrow, CV_16U, 3000.0, 1000.0);
  ASSERT_TRUE(cv::imwrite(pgm, narrow));
  cv::Mat(1.0 - f).convertTo(full, CV_16U, 65535.0);
  ASSERT_TRUE(cv::imwrite(tif, full));
  ASSERT_EQ(cv::imread(pgm, cv::IMREAD_ANYDEPTH).depth(), CV_16U);
  ASSERT_EQ(cv::imread(tif, cv::IMREAD_ANYDEPTH).depth(), CV_16U);

  const ImagePacking a = packingFromImage(optionsFor(pgm));
  const Errors ea = compare(k.disks, a, "16-bit PGM, levels 1000-4000, Otsu");
  EXPECT_LT(ea.maxCentre, 0.5);
  EXPECT_LT(ea.maxRadius, 0.5);
  EXPECT_NEAR(a.threshold, 2500.0 / 65535, 300.0 / 65535);

  auto o = optionsFor(tif);
  o.solidIsDark = true;
  o.threshold = 0.4;
  const ImagePacking b = packingFromImage(o);
  EXPECT_DOUBLE_EQ(b.threshold, 0.4);
  const Errors eb = compare(k.disks, b, "16-bit TIFF, dark solid, threshold 0.4");
  EXPECT_LT(eb.maxCentre, 0.5);
  EXPECT_LT(eb.maxRadius, 0.5);
}

// A binary image (0/255, a pixel solid when its centre is in a disk): the boundary is known to
// the pixel only, so every threshold between the two levels gives the same disks.
TEST(ImagePacking, BinaryImage) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string png = dir.file("binary.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, png, false);
  const cv::Mat img = cv::imread(png, cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(cv::countNonZero((img != 0) & (img != 255)), 0);
  const ImagePacking a = packingFromImage(optionsFor(png));
  const Errors ea = compare(k.disks, a, "binary PNG, Otsu");
  EXPECT_LT(ea.maxCentre, 0.5);
  EXPECT_LT(ea.maxRadius, 0.5);
  auto o = optionsFor(png);
  o.threshold = 0.2;
  const ImagePacking b = packingFromImage(o);
  const Errors eb = compare(k.disks, b, "binary PNG, threshold 0.2");
  EXPECT_LT(eb.maxCentre, 0.5);
  EXPECT_LT(eb.maxRadius, 0.5);
}

// A colour image (the grey packing in blue and green, red half as bright) is read as grey.
TEST(ImagePacking, ColourImage) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string grey = dir.file("grey.png"), colour = dir.file("colour.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, grey);
  const cv::Mat g = cv::imread(grey, cv::IMREAD_GRAYSCALE);
  cv::Mat half, bgr;
  g.convertTo(half, CV_8U, 0.5);
  cv::merge(std::vector<cv::Mat>{g, g, half}, bgr);
  ASSERT_TRUE(cv::imwrite(colour, bgr));
  const Errors e = compare(k.disks, packingFromImage(optionsFor(colour)), "colour PNG, Otsu");
  EXPECT_LT(e.maxCentre, 0.5);
  EXPECT_LT(e.maxRadius, 0.5);
}

TEST(ImagePacking, HoughOnTheCleanImage) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string png = dir.file("packing.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, png);
  auto o = optionsFor(png);
  o.method = ImageMethod::Hough;
  o.minRadius = 5 * kPixel;
  const ImagePacking found = packingFromImage(o);
  const Errors e = compare(k.disks, found, "clean PNG, Hough");
  EXPECT_LT(e.maxCentre, 1.5);
  EXPECT_LT(e.maxRadius, 1.5);
}

TEST(ImagePacking, MinimumRadiusDropsSmallDisks) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string png = dir.file("packing.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, png);
  auto o = optionsFor(png);
  o.minRadius = 14 * kPixel;
  const ImagePacking found = packingFromImage(o);
  std::printf("minimum radius 14 px: %zu disks\n", found.particles.size());
  const auto big = std::count_if(k.disks.begin(), k.disks.end(),
                                 [](const Particle& p) { return p.radius >= 14 * kPixel; });
  EXPECT_NEAR(static_cast<double>(found.particles.size()), static_cast<double>(big), 1.0);
  for (const auto& p : found.particles) EXPECT_GE(p.radius, 14 * kPixel);
}

TEST(ImagePacking, Refusals) {
  TempDir dir;
  expectRefusal(optionsFor(dir.file("missing.png")), "no such file");

  const std::string corrupt = dir.file("corrupt.png");
  {
    std::ofstream out(corrupt, std::ios::binary);
    std::mt19937 rng(5);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>(rng() & 0xff));
  }
  expectRefusal(optionsFor(corrupt), "cannot be read");

  const std::string black = dir.file("black.png"), white = dir.file("white.png");
  ASSERT_TRUE(cv::imwrite(black, cv::Mat(40, 50, CV_8U, cv::Scalar(0))));
  ASSERT_TRUE(cv::imwrite(white, cv::Mat(40, 50, CV_8U, cv::Scalar(255))));
  expectRefusal(optionsFor(black), "empty after thresholding");
  auto o = optionsFor(black);
  o.threshold = 0.5;
  expectRefusal(o, "no solid");
  o = optionsFor(white);
  o.threshold = 0.5;
  expectRefusal(o, "all solid");

  // Specks only: the cleaning leaves nothing.
  const std::string specks = dir.file("specks.png");
  cv::Mat s(40, 50, CV_8U, cv::Scalar(0));
  for (int i = 3; i < 45; i += 7) s.at<uchar>(i % 37, i) = 255;
  ASSERT_TRUE(cv::imwrite(specks, s));
  expectRefusal(optionsFor(specks), "no disks found");

  const std::string good = dir.file("good.png");
  renderPacking(knownPacking().disks, kPixel, kWidth, kHeight, false, good);
  for (double t : {-0.1, 1.5}) {
    o = optionsFor(good);
    o.threshold = t;
    expectRefusal(o, "threshold");
  }
  for (double px : {0.0, -3e-4}) {
    o = optionsFor(good);
    o.pixelSize = px;
    expectRefusal(o, "pixel size must be > 0");
  }
  // A method is one of choices.h's: the case key refuses any other text.
  EXPECT_FALSE(parseChoice<ImageMethod>("watershed"));
  EXPECT_EQ(parseChoice<ImageMethod>("hough"), ImageMethod::Hough);
}

// The dense bed, clean and blurred + noisy as above: separating the many touching disks.
TEST(ImagePacking, DensePackingComesBack) {
  TempDir dir;
  const Known& k = densePacking();
  const std::string clean = dir.file("dense.png"), noisy = dir.file("dense_noisy.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, clean);
  const Errors a = compare(k.disks, packingFromImage(optionsFor(clean)), "dense PNG, Otsu");
  EXPECT_LT(a.maxCentre, 0.5);
  EXPECT_LT(a.maxRadius, 0.5);
  blurAndNoise(clean, noisy);
  const Errors b =
      compare(k.disks, packingFromImage(optionsFor(noisy)), "dense blurred + noisy PNG, Otsu");
  EXPECT_LT(b.maxCentre, 1.0);
  EXPECT_LT(b.maxRadius, 1.0);
}

// A header claiming more pixels than the cap (100 megapixels) is refused before decoding, with
// the file and the claimed size named: PNG (IHDR), TIFF (first IFD, both byte orders, SHORT and
// LONG sizes) and PGM (text header, with a comment). None of these files holds pixel data.
TEST(ImagePacking, HugeImageRefusedFromItsHeader) {
  TempDir dir;
  struct Case {
    std::string name, bytes, size;
  };
  const std::vector<Case> cases = {
      {"huge.png", pngHeader(50000, 50000), "50000 x 50000"},
      {"big.png", pngHeader(30000, 30000), "30000 x 30000"},
      {"over.png", pngHeader(10000, 10001), "10000 x 10001"},
      {"little.tif", tiffHeader(50000, 50000, false, 3), "50000 x 50000"},
      {"big_endian.tif", tiffHeader(70000, 20000, true, 4), "70000 x 20000"},
      {"huge.pgm", "P5\n# a comment\n60000 60000\n255\n", "60000 x 60000"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.file(c.name);
    writeBytes(path, c.bytes);
    expectRefusal(optionsFor(path), "the header claims " + c.size + " pixels");
    expectRefusal(optionsFor(path), "above the cap of 100 megapixels");
    // The same through the in-memory entry point (the fuzz target's).
    try {
      packingFromImageData(c.bytes, optionsFor(path));
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("above the cap"), std::string::npos) << e.what();
    }
  }
}

// What OpenCV refuses with an exception of its own (a BMP header claiming 60000 x 60000 pixels,
// above OpenCV's limit) comes back as one line naming the file, without OpenCV's text.
TEST(ImagePacking, OpenCvExceptionTextNeverReachesTheUser) {
  TempDir dir;
  const std::string path = dir.file("huge.bmp");
  std::string bmp = "BM" + integer(54, 4, false) + integer(0, 4, false) + integer(54, 4, false);
  bmp += integer(40, 4, false) + integer(60000, 4, false) + integer(60000, 4, false);
  bmp += integer(1, 2, false) + integer(24, 2, false) + std::string(24, '\0');
  writeBytes(path, bmp);
  expectRefusal(optionsFor(path), "cannot be read as an image");
  try {
    packingFromImage(optionsFor(path));
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find("OpenCV"), std::string::npos) << m;
    EXPECT_EQ(m.find("Assertion"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // A PNG cut in half: libpng's own "libpng error: ..." line does not reach standard error.
  const std::string png = dir.file("whole.png"), cut = dir.file("cut.png");
  renderPacking(knownPacking().disks, kPixel, kWidth, kHeight, false, png);
  std::ifstream in(png, std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  writeBytes(cut, whole.substr(0, whole.size() / 2));
  testing::internal::CaptureStderr();
  try {
    packingFromImage(optionsFor(cut));
    ADD_FAILURE() << cut << ": accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be read as an image"), std::string::npos);
  }
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed, "") << "printed on standard error: " << printed;
}

// A device without end (/dev/zero has size 0) is read up to the cap of 512 MiB and refused
// naming the cap.
TEST(ImagePacking, EndlessFileRefusedAtTheByteCap) {
  if (!fs::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  expectRefusal(optionsFor("/dev/zero"), "the cap for an image file is 512 MiB");
}

namespace {

// The fits' residuals [px]: largest, and largest as a fraction of the radius.
void printFits(const ImagePacking& p, const std::string& what) {
  double worst = 0, worstFraction = 0;
  for (std::size_t k = 0; k < p.fits.size(); ++k) {
    worst = std::max(worst, p.fits[k].residualPx);
    worstFraction = std::max(worstFraction, p.fits[k].residualPx * kPixel / p.particles[k].radius);
  }
  std::printf(
      "[%s] %zu disks, coverage of the solid %.3f, largest residual %.3f px (%.1f %% of "
      "its radius), %zu warnings\n",
      what.c_str(), p.particles.size(), p.diskCoverage, worst, 100 * worstFraction,
      p.warnings.size());
  for (const auto& w : p.warnings) std::printf("  warning: %s\n", w.c_str());
}

bool anyWarning(const ImagePacking& p, const std::string& fragment) {
  return std::any_of(p.warnings.begin(), p.warnings.end(),
                     [&](const std::string& w) { return w.find(fragment) != std::string::npos; });
}

}  // namespace

// Each disk's fit residual is reported; the clean and the blurred, noisy renders of the known
// packings give no warning, their residuals far under the poor-fit bound.
TEST(ImagePacking, FitResidualsOfKnownPackings) {
  TempDir dir;
  for (const Known* k : {&knownPacking(), &densePacking()}) {
    const std::string clean = dir.file("clean.png"), noisy = dir.file("noisy.png");
    renderPacking(k->disks, kPixel, kWidth, kHeight, false, clean);
    blurAndNoise(clean, noisy);
    for (const std::string& path : {clean, noisy}) {
      const ImagePacking p = packingFromImage(optionsFor(path));
      printFits(p, path == clean ? "clean" : "blurred + noisy");
      ASSERT_EQ(p.fits.size(), p.particles.size());
      EXPECT_TRUE(p.warnings.empty()) << p.warnings.front();
      EXPECT_GT(p.diskCoverage, 0.95);
      for (std::size_t i = 0; i < p.fits.size(); ++i) {
        EXPECT_GT(p.fits[i].points, 8);
        EXPECT_FALSE(p.fits[i].poor);
        EXPECT_NEAR(p.fits[i].residual, p.fits[i].residualPx * kPixel, 1e-15);
        // Measured: under 0.2 px clean, under 0.75 px blurred and noisy.
        EXPECT_LT(p.fits[i].residualPx, path == clean ? 0.25 : kPoorFitFloor) << "disk " << i + 1;
      }
    }
  }
}

// Particles dark on a bright background read without solid_is_dark: the pore space is taken
// for the solid, and the polarity warning says so and names the switch.
TEST(ImagePacking, InvertedPolarityIsWarnedAbout) {
  TempDir dir;
  for (const Known* k : {&knownPacking(), &densePacking()}) {
    const std::string png = dir.file("dark.png");
    renderPacking(k->disks, kPixel, kWidth, kHeight, true, png);
    const ImagePacking p = packingFromImage(optionsFor(png));
    printFits(p, "dark solid read as bright");
    EXPECT_TRUE(p.inverted);
    EXPECT_TRUE(anyWarning(p, "the polarity looks inverted")) << p.warnings.size();
    EXPECT_TRUE(anyWarning(p, "--solid-dark (packing.solid_is_dark = true)"));
    EXPECT_LT(p.diskCoverage, kPolarityCoverage);
    for (const auto& w : p.warnings) EXPECT_EQ(w.rfind(png + ": image: ", 0), 0u) << w;
    // Read the right way round: no warning.
    auto o = optionsFor(png);
    o.solidIsDark = true;
    const ImagePacking right = packingFromImage(o);
    EXPECT_FALSE(right.inverted);
    EXPECT_TRUE(right.warnings.empty()) << right.warnings.front();
  }
}

// A square is no disk: its one "disk" fits poorly, and the warning names it and its residual.
TEST(ImagePacking, SquareGivesAPoorFitWarning) {
  TempDir dir;
  const std::string png = dir.file("square.png");
  cv::Mat img(200, 200, CV_8U, cv::Scalar(0));
  img(cv::Rect(50, 50, 100, 100)).setTo(255);
  ASSERT_TRUE(cv::imwrite(png, img));
  const ImagePacking p = packingFromImage(optionsFor(png));
  printFits(p, "square");
  ASSERT_FALSE(p.fits.empty());
  EXPECT_TRUE(p.fits[0].poor);
  EXPECT_GT(p.fits[0].residualPx, kPoorFitFraction * p.particles[0].radius / kPixel);
  EXPECT_TRUE(anyWarning(p, "disk 1 at (100.0, 100.0) px")) << p.warnings.size();
  EXPECT_TRUE(anyWarning(p, "fits its boundary poorly"));
  EXPECT_FALSE(p.inverted);
  EXPECT_FALSE(anyWarning(p, "polarity"));
}

// One dark disk on a bright background, read as bright: the four corners come back as "disks"
// that cover most of the bright phase but fit poorly, with a solid fraction of 0.87.
TEST(ImagePacking, DarkDiskReadAsBrightIsWarnedAbout) {
  TempDir dir;
  const std::string png = dir.file("dark_disk.png");
  Particle disk;
  disk.x = disk.y = 100 * kPixel;
  disk.radius = 40 * kPixel;
  renderPacking({disk}, kPixel, 200, 200, true, png);
  const ImagePacking p = packingFromImage(optionsFor(png));
  printFits(p, "a dark disk read as bright");
  EXPECT_TRUE(p.inverted);
  EXPECT_TRUE(anyWarning(p, "the polarity looks inverted"));
  auto o = optionsFor(png);
  o.solidIsDark = true;
  const ImagePacking right = packingFromImage(o);
  ASSERT_EQ(right.particles.size(), 1u);
  EXPECT_FALSE(right.inverted);
  EXPECT_TRUE(right.warnings.empty()) << right.warnings.front();
}

// One background pixel inside a disk (as 10 % noise makes, some 5 standard deviations off, about
// once in ten renders of the default bed): the hole is filled, the disk comes back whole.
TEST(ImagePacking, HoleInsideADiskIsFilled) {
  TempDir dir;
  const Known& k = knownPacking();
  const std::string clean = dir.file("clean.png"), holed = dir.file("holed.png");
  renderPacking(k.disks, kPixel, kWidth, kHeight, false, clean);
  cv::Mat img = cv::imread(clean, cv::IMREAD_GRAYSCALE);
  // A pixel of each of the largest five disks, an eighth of the radius from the centre: the
  // distance map's peak moves to the far side of the hole, 0.44 radii off, farther than the fit
  // may move it.
  std::vector<Particle> big = k.disks;
  std::sort(big.begin(), big.end(),
            [](const Particle& a, const Particle& b) { return a.radius > b.radius; });
  for (int n = 0; n < 5; ++n) {
    const double u = big[n].x / kPixel + big[n].radius / kPixel / 8,
                 v = kHeight - big[n].y / kPixel;
    img.at<uchar>(static_cast<int>(v), static_cast<int>(u)) = 0;
  }
  ASSERT_TRUE(cv::imwrite(holed, img));
  const ImagePacking found = packingFromImage(optionsFor(holed));
  EXPECT_EQ(found.holesFilled, 5);
  const Errors e = compare(k.disks, found, "clean PNG, a hole in each of 5 disks");
  EXPECT_LT(e.maxCentre, 0.5);
  EXPECT_LT(e.maxRadius, 0.5);
  EXPECT_TRUE(found.warnings.empty()) << found.warnings.front();
}

// The default bed (cases/column_packing.csv: 90 disks of radius 37-54 px at 0.1 mm a pixel),
// rendered, blurred by 1.5 px and given Gaussian noise of 0, 5 and 10 % of the range with several
// seeds: every disk comes back within 1 px (centre and radius), the bound of the blurred, noisy
// renders above. Such noise darkens a pixel inside a disk (5 standard deviations) in about one
// 10 % render in ten, which put a disk 18.6 px off with r = 30 px instead of 48 before holes were
// filled: each noisy render here also gets one such pixel, a quarter of the radius from the centre
// of one of its disks.
TEST(ImagePacking, DefaultBedAtSeveralNoiseLevels) {
  TempDir dir;
  const auto bed = readParticleFile(std::string(LBDEM_SOURCE_DIR) + "/cases/column_packing.csv");
  ASSERT_EQ(bed.size(), 90u);
  const double pixel = 1e-4;
  const int width = 600, height = 1600;  // 0.06 m wide, to 0.16 m (the bed's top: 0.156 m)
  const std::string clean = dir.file("bed.png"), noisy = dir.file("bed_noisy.png");
  renderPacking(bed, pixel, width, height, false, clean);
  struct Level {
    double sigma;
    int seeds;
  };
  for (const Level level : {Level{0.0, 1}, Level{0.05, 3}, Level{0.10, 12}}) {
    for (int seed = 1; seed <= level.seeds; ++seed) {
      blurAndNoise(clean, noisy, level.sigma, static_cast<std::uint64_t>(seed));
      if (level.sigma > 0) {
        cv::Mat img = cv::imread(noisy, cv::IMREAD_GRAYSCALE);
        const Particle& p = bed[(7 * seed) % bed.size()];
        const double u = p.x / pixel + 0.25 * p.radius / pixel, v = height - p.y / pixel;
        img.at<uchar>(static_cast<int>(v), static_cast<int>(u)) = 0;
        ASSERT_TRUE(cv::imwrite(noisy, img));
      }
      auto o = optionsFor(noisy);
      o.pixelSize = pixel;
      const ImagePacking found = packingFromImage(o);
      char what[96];
      std::snprintf(what, sizeof what, "default bed, noise %.0f %%, seed %d, %d holes filled",
                    100 * level.sigma, seed, found.holesFilled);
      const Errors e = compare(bed, found, what, pixel);
      EXPECT_LT(e.maxCentre, 1.0) << what;
      EXPECT_LT(e.maxRadius, 1.0) << what;
      EXPECT_TRUE(found.warnings.empty()) << what << ": " << found.warnings.front();
    }
  }
}
