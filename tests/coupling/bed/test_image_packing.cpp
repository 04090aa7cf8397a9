// Disks from an image of a section: known packings rendered by renderPacking (clean, blurred and
// noisy, dark solid, 16 bit, binary) come back disk for disk; bad options are refused with the
// image's path in the message. Each check prints its measured errors in pixels. The size caps,
// fit quality and hole filling are in test_image_checks.cpp.
#include "image_test_support.h"

using namespace image_test;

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
