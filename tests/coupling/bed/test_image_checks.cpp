// What an image packing refuses and warns about: images too large by their header or their
// bytes, OpenCV's own text kept from the user, each disk's fit residual with the poor-fit and
// polarity warnings, and the holes a stray pixel makes in a disk (the default bed at several
// noise levels).
#include "image_test_support.h"

using namespace image_test;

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
