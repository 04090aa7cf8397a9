// Spheres from a 3D image stack: the sphere fit, the exact render, and known packings rendered,
// blurred and noisy, written in each format lbdem reads (by ITK's writers here; by independent
// writers in tests/cli/image_stacks.py) come back sphere for sphere. Bad stacks are refused
// with the stack's path in the message. Each check prints its measured errors in voxels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "ball_fit.h"
#include "case_config.h"
#include "image_stack.h"
#include "image_test_support.h"
#include "packing.h"
#include "particle_file.h"
#include "simulation.h"
#include "stack_packing.h"

using namespace lbdem::coupling;
using image_test::Errors;
using image_test::TempDir;
namespace fs = std::filesystem;

namespace {

constexpr double kVoxel = 3e-4;                     // [m]
constexpr std::array<int, 3> kSize = {64, 56, 48};  // not a cube: an axis mix-up fails

struct KnownStack {
  std::vector<Particle> spheres;
  int contacts = 0;
};

// Random sequential addition (fixed seed) of spheres of radius 5-8 voxels, wholly inside the
// stack with a voxel to spare; every third placed in contact with an earlier one, the others at
// least 1.5 voxels from all.
const KnownStack& knownStack() {
  static const KnownStack known = [] {
    KnownStack k;
    std::mt19937 rng(20261217);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int attempt = 0; attempt < 20000 && k.spheres.size() < 26; ++attempt) {
      Particle p;
      p.radius = (5.0 + 3.0 * unit(rng)) * kVoxel;
      const bool touch = k.spheres.size() % 3 == 2;
      if (touch) {
        const Particle& q = k.spheres[static_cast<std::size_t>(unit(rng) * k.spheres.size())];
        const double th = std::acos(2 * unit(rng) - 1), ph = 2 * M_PI * unit(rng);
        const double d = q.radius + p.radius;
        p.x = q.x + d * std::sin(th) * std::cos(ph);
        p.y = q.y + d * std::sin(th) * std::sin(ph);
        p.z = q.z + d * std::cos(th);
      } else {
        p.x = unit(rng) * kSize[0] * kVoxel;
        p.y = unit(rng) * kSize[1] * kVoxel;
        p.z = unit(rng) * kSize[2] * kVoxel;
      }
      const double c[3] = {p.x, p.y, p.z};
      bool ok = true;
      for (int a = 0; a < 3; ++a)
        ok = ok && c[a] - p.radius > kVoxel && c[a] + p.radius < (kSize[a] - 1) * kVoxel;
      int touching = 0;
      for (const auto& q : k.spheres) {
        const double gap = std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) +
                                     (p.z - q.z) * (p.z - q.z)) -
                           p.radius - q.radius;
        if (gap < -1e-12 * kVoxel) ok = false;
        if (std::abs(gap) <= 1e-12 * kVoxel)
          ++touching;
        else if (gap < 1.5 * kVoxel)
          ok = false;
      }
      if (!ok) continue;
      k.contacts += touching;
      p.id = static_cast<long>(k.spheres.size() + 1);
      k.spheres.push_back(p);
    }
    return k;
  }();
  return known;
}

// Separable Gaussian blur (sigma in voxels, reflecting faces) and Gaussian noise of `noise`
// times the range (fixed seed), clipped to [0, 1].
GreyVolume blurAndNoise(GreyVolume v, double sigma, double noise) {
  const int half = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> w(2 * half + 1);
  double sum = 0;
  for (int t = -half; t <= half; ++t) sum += w[t + half] = std::exp(-0.5 * t * t / (sigma * sigma));
  for (auto& x : w) x /= sum;
  const std::size_t stride[3] = {1, static_cast<std::size_t>(v.size[0]),
                                 static_cast<std::size_t>(v.size[0]) * v.size[1]};
  for (int a = 0; a < 3; ++a) {
    std::vector<float> out(v.grey.size());
    for (int k = 0; k < v.size[2]; ++k)
      for (int j = 0; j < v.size[1]; ++j)
        for (int i = 0; i < v.size[0]; ++i) {
          const int at[3] = {i, j, k};
          double s = 0;
          for (int t = -half; t <= half; ++t) {
            int q = at[a] + t;
            if (q < 0) q = -q - 1;
            if (q >= v.size[a]) q = 2 * v.size[a] - q - 1;
            s += w[t + half] * v.grey[v.index(i, j, k) + (q - at[a]) * stride[a]];
          }
          out[v.index(i, j, k)] = static_cast<float>(s);
        }
    v.grey = std::move(out);
  }
  std::mt19937 rng(77);
  std::normal_distribution<double> gauss(0.0, noise);
  for (auto& x : v.grey) x = static_cast<float>(std::clamp(x + gauss(rng), 0.0, 1.0));
  return v;
}

// The errors of found spheres against the truth, in voxels of `voxel` (image_test_support.h).
Errors compare(const std::vector<Particle>& truth, const ImagePacking& found,
               const std::string& what, double voxel = kVoxel) {
  return image_test::compare(truth, found, what, voxel, "voxels");
}

ImagePackingOptions options(const std::string& path, double voxel = kVoxel) {
  ImagePackingOptions o;
  o.image = path;
  o.pixelSize = voxel;
  return o;
}

void expectRefusal(const std::function<void()>& read, const std::string& file,
                   const std::string& key, const std::string& fragment) {
  try {
    read();
    ADD_FAILURE() << file << ": accepted, expected a refusal containing '" << fragment << "'";
  } catch (const InputError& e) {
    const std::string m = e.what();
    std::printf("refused: %s\n", m.c_str());
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.key(), key) << m;
    EXPECT_NE(m.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "more than one line: " << m;
  }
}

}  // namespace

TEST(StackPacking, KnownPackingIsTheGeneratorsChoice) {
  const KnownStack& k = knownStack();
  std::printf("known stack: %zu spheres, %d contacts\n", k.spheres.size(), k.contacts);
  EXPECT_GE(k.spheres.size(), 20u);
  EXPECT_GE(k.contacts, 5);
}

// Points on a sphere give it back to round-off; a hemisphere covers half the directions.
TEST(StackPacking, SphereFitOfExactPoints) {
  using detail::Ball;
  using detail::BallPoint;
  const Ball<3> truth{{10.25, -3.5, 7.125}, 6.75};
  std::vector<BallPoint<3>> all, upper;
  const int n = 400;
  for (int m = 0; m < n; ++m) {  // a Fibonacci lattice on the sphere
    const double z = 1 - 2 * (m + 0.5) / n, rho = std::sqrt(1 - z * z);
    const double ph = m * M_PI * (3 - std::sqrt(5.0));
    const BallPoint<3> p{{truth.c[0] + truth.r * rho * std::cos(ph),
                          truth.c[1] + truth.r * rho * std::sin(ph), truth.c[2] + truth.r * z},
                         {0, 0, z > 0 ? 1.0 : -1.0}};
    all.push_back(p);
    if (z > 0) upper.push_back(p);
  }
  for (const auto* pts : {&all, &upper}) {
    const auto f =
        detail::robustBallFit<3>(*pts, {{truth.c[0] + 1, truth.c[1] - 1, truth.c[2]}, 5});
    ASSERT_TRUE(f.ok);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.ball.c[a], truth.c[a], 1e-9);
    EXPECT_NEAR(f.ball.r, truth.r, 1e-9);
  }
  std::vector<int> idxAll(all.size()), idxUpper(upper.size());
  std::iota(idxAll.begin(), idxAll.end(), 0);
  std::iota(idxUpper.begin(), idxUpper.end(), 0);
  EXPECT_DOUBLE_EQ(detail::directionCoverage<3>(all, idxAll, truth), 1.0);
  EXPECT_DOUBLE_EQ(detail::directionCoverage<3>(upper, idxUpper, truth), 0.5);
}

// The render is exact: the grey levels add up to the spheres' volume in voxels.
TEST(StackPacking, RenderCoversTheSpheresVolume) {
  const KnownStack& k = knownStack();
  const GreyVolume v = renderSpheres(k.spheres, kVoxel, kSize);
  double grey = 0, volume = 0;
  for (float g : v.grey) grey += g;
  for (const auto& p : k.spheres) volume += 4.0 / 3.0 * M_PI * std::pow(p.radius / kVoxel, 3);
  std::printf("rendered %.6f voxels of solid, spheres %.6f\n", grey, volume);
  EXPECT_NEAR(grey, volume, 1e-5 * volume);  // float levels
}

// The exact render: the level crossing on a voxel face, interpolated linearly between two
// partial volumes, lies within some 0.05 voxel of the surface for radii of 5 voxels or more, and
// each fit averages over a thousand crossings: 0.05 voxel bounds the worst sphere (measured:
// 0.013).
TEST(StackPacking, CleanStackComesBack) {
  const KnownStack& k = knownStack();
  const ImagePacking found =
      packingFromVolume(renderSpheres(k.spheres, kVoxel, kSize), options("clean stack"));
  EXPECT_EQ(found.width, kSize[0]);
  EXPECT_EQ(found.height, kSize[1]);
  EXPECT_EQ(found.depth, kSize[2]);
  const Errors e = compare(k.spheres, found, "clean stack, Otsu");
  EXPECT_LT(e.maxCentre, 0.05);
  EXPECT_LT(e.maxRadius, 0.05);
  EXPECT_FALSE(found.inverted);
  for (const auto& f : found.fits) EXPECT_FALSE(f.poor);
}

// Blurred (sigma 1 voxel) and noisy (sigma 5 % of the range), then written as 8 bits by each
// of ITK's writers and read back. The blur moves the half-level surface of a sphere of radius R
// inward by about sigma^2 / R (0.12-0.2 voxel here), the noise adds some 0.02; a quarter of a
// voxel bounds them (measured: 0.062 centre, 0.10 radius). The docs state half a voxel for a
// scan, whose blur is not known.
TEST(StackPacking, BlurredNoisyStackComesBackFromEachFormat) {
  TempDir dir;
  const KnownStack& k = knownStack();
  const GreyVolume noisy = blurAndNoise(renderSpheres(k.spheres, kVoxel, kSize), 1.0, 0.05);
  const Errors memory = compare(k.spheres, packingFromVolume(noisy, options("blurred + noisy")),
                                "blurred + noisy, in memory");
  EXPECT_LT(memory.maxCentre, 0.25);
  EXPECT_LT(memory.maxRadius, 0.25);
  struct Written {
    StackFormat format;
    std::string path;
    bool headerSpacing;
  };
  const std::vector<Written> formats = {
      {StackFormat::Nifti, dir.file("stack.nii.gz"), true},
      {StackFormat::MultiPageTiff, dir.file("stack.tif"), false},
      {StackFormat::PngSlices, dir.file("png_slices"), false},
      {StackFormat::DicomSeries, dir.file("dicom"), true},
  };
  for (const auto& w : formats) {
    writeImageStack(noisy, w.path, w.format);
    ASSERT_TRUE(isImageStack(w.path)) << w.path;
    const GreyVolume back = readImageStack(w.path);
    EXPECT_EQ(back.size, kSize) << back.format;
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(back.spacing[a], w.headerSpacing ? kVoxel : 0.0, 1e-9) << back.format;
    double worst = 0;  // 8 bits: half a level
    for (std::size_t v = 0; v < back.grey.size(); ++v)
      worst = std::max(worst, std::abs(double(back.grey[v]) - noisy.grey[v]));
    EXPECT_LE(worst, 0.5 / 255 + 1e-6) << back.format;
    // The header's spacing where there is one, the given one otherwise.
    const ImagePacking found = packingFromStack(options(w.path, w.headerSpacing ? 0.0 : kVoxel));
    const Errors e = compare(k.spheres, found, back.format);
    EXPECT_LT(e.maxCentre, 0.25) << back.format;
    EXPECT_LT(e.maxRadius, 0.25) << back.format;
  }
  // PNG slices have no spacing: the voxel size must be given.
  expectRefusal([&] { packingFromStack(options(dir.file("png_slices"), 0.0)); },
                dir.file("png_slices"), "pixel_size", "states no voxel size");
}

// Anisotropic voxels (twice as long along z, as MRI slices often are): the stack's slices
// averaged in pairs, which is the exact partial volume of the long voxels. The crossings along z
// are interpolated over twice the length: twice the clean stack's 0.05 voxel bounds them
// (measured: 0.027 centre, 0.042 radius).
TEST(StackPacking, AnisotropicVoxels) {
  const KnownStack& k = knownStack();
  const GreyVolume fine = renderSpheres(k.spheres, kVoxel, kSize);
  GreyVolume coarse = fine;
  coarse.size[2] = kSize[2] / 2;
  coarse.spacing = {kVoxel, kVoxel, 2 * kVoxel};
  coarse.grey.assign(static_cast<std::size_t>(kSize[0]) * kSize[1] * coarse.size[2], 0.0f);
  for (int kk = 0; kk < coarse.size[2]; ++kk)
    for (int j = 0; j < kSize[1]; ++j)
      for (int i = 0; i < kSize[0]; ++i)
        coarse.grey[coarse.index(i, j, kk)] =
            0.5f * (fine.grey[fine.index(i, j, 2 * kk)] + fine.grey[fine.index(i, j, 2 * kk + 1)]);
  const ImagePacking found = packingFromVolume(coarse, options("anisotropic", 0.0));
  EXPECT_DOUBLE_EQ(found.voxelUnit, kVoxel);
  const Errors e = compare(k.spheres, found, "0.3 x 0.3 x 0.6 mm voxels");
  EXPECT_LT(e.maxCentre, 0.1);
  EXPECT_LT(e.maxRadius, 0.1);
}

// Dark particles on a bright background: with solid_is_dark the same spheres; without it, the
// pore is taken for solid, its "spheres" cover too little of it, and the polarity is reported
// inverted.
TEST(StackPacking, DarkSolid) {
  const KnownStack& k = knownStack();
  const GreyVolume dark = renderSpheres(k.spheres, kVoxel, kSize, true);
  ImagePackingOptions o = options("dark stack");
  o.solidIsDark = true;
  const Errors e = compare(k.spheres, packingFromVolume(dark, o), "dark solid");
  EXPECT_LT(e.maxCentre, 0.05);  // as the clean stack
  EXPECT_LT(e.maxRadius, 0.05);
  o.solidIsDark = false;
  const ImagePacking wrong = packingFromVolume(dark, o);
  std::printf("dark stack read as bright: %zu \"spheres\" covering %.0f %% of the pore space\n",
              wrong.particles.size(), 100 * wrong.diskCoverage);
  EXPECT_TRUE(wrong.inverted);
  ASSERT_FALSE(wrong.warnings.empty());
  EXPECT_NE(wrong.warnings.front().find("polarity looks inverted"), std::string::npos);
}

// Slices named without zero padding are read in the natural order of their names.
TEST(StackPacking, SlicesInNaturalOrder) {
  TempDir dir;
  const KnownStack& k = knownStack();
  const GreyVolume v = renderSpheres(k.spheres, kVoxel, kSize);
  const std::string padded = dir.file("padded"), bare = dir.file("bare");
  writeImageStack(v, padded, StackFormat::PngSlices);
  fs::create_directories(bare);
  for (int s = 0; s < kSize[2]; ++s) {
    char name[32];
    std::snprintf(name, sizeof name, "slice_%04d.png", s);
    fs::copy_file(fs::path(padded) / name,
                  fs::path(bare) / ("slice_" + std::to_string(s) + ".png"));
  }
  const GreyVolume a = readImageStack(padded), b = readImageStack(bare);
  EXPECT_EQ(a.grey, b.grey);
  EXPECT_EQ(a.format, "PNG slices");
}

TEST(StackPacking, Refusals) {
  TempDir dir;
  const KnownStack& k = knownStack();
  const GreyVolume v = renderSpheres(k.spheres, kVoxel, kSize);
  const auto read = [](const std::string& p, std::uint64_t cap = kMaxStackVoxels) {
    return [p, cap] { readImageStack(p, cap); };
  };
  expectRefusal(read(dir.file("nope.nii")), dir.file("nope.nii"), "image", "no such file");
  const std::string empty = dir.file("empty");
  fs::create_directories(empty);
  expectRefusal(read(empty), empty, "image", "no DICOM series and no PNG or TIFF slices");
  std::ofstream(dir.file("empty/notes.txt")) << "not a slice\n";
  expectRefusal(read(empty), empty, "image", "no DICOM series and no PNG or TIFF slices");

  // A single 2D image is no stack.
  GreyVolume flat = v;
  flat.size[2] = 1;
  flat.grey.resize(static_cast<std::size_t>(kSize[0]) * kSize[1]);
  writeImageStack(flat, dir.file("flat.tif"), StackFormat::MultiPageTiff);
  EXPECT_FALSE(isImageStack(dir.file("flat.tif")));
  expectRefusal(read(dir.file("flat.tif")), dir.file("flat.tif"), "image", "a single 2D image");

  // Slices of two sizes.
  const std::string mixed = dir.file("mixed");
  writeImageStack(v, mixed, StackFormat::PngSlices);
  GreyVolume small = flat;
  small.size = {10, 10, 2};
  small.grey.assign(200, 0.5f);
  writeImageStack(small, dir.file("small"), StackFormat::PngSlices);
  fs::copy_file(dir.file("small/slice_0000.png"), dir.file("mixed/slice_9999.png"));
  expectRefusal(read(mixed), dir.file("mixed/slice_9999.png"), "image",
                "the slices of a stack have one size");

  // Over the voxel cap, from the header.
  writeImageStack(v, dir.file("stack.nii"), StackFormat::Nifti);
  expectRefusal(read(dir.file("stack.nii"), 1000), dir.file("stack.nii"), "image",
                "over the 1000 voxels lbdem reads");

  // Two DICOM series in one folder (each folder written gets its own series UID).
  const std::string two = dir.file("two_series");
  writeImageStack(v, two, StackFormat::DicomSeries);
  writeImageStack(small, dir.file("other_series"), StackFormat::DicomSeries);
  for (const auto& f : fs::directory_iterator(dir.file("other_series")))
    fs::copy_file(f.path(), fs::path(two) / ("other_" + f.path().filename().string()));
  expectRefusal(read(two), two, "image", "2 DICOM series in one folder");

  // Options: Hough is 2D only; a uniform stack has no solid.
  ImagePackingOptions hough = options(dir.file("stack.nii"));
  hough.method = ImageMethod::Hough;
  expectRefusal([&] { packingFromStack(hough); }, dir.file("stack.nii"), "method",
                "finds circles in a 2D section");
  GreyVolume uniform = v;
  std::fill(uniform.grey.begin(), uniform.grey.end(), 0.25f);
  expectRefusal([&] { packingFromVolume(uniform, options("uniform")); }, "uniform", "image",
                "the stack is uniform");
}

// Damaged stacks, made from good ones written by writeImageStack: refused in one line naming
// the file (the slice, in a folder), never read as zeros and never an abort.
TEST(StackPacking, DamagedStacksRefused) {
  TempDir dir;
  const KnownStack& k = knownStack();
  const GreyVolume v = renderSpheres(k.spheres, kVoxel, kSize);
  const auto read = [](const std::string& p) { return [p] { readImageStack(p); }; };
  const auto bytesOf = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const auto write = [](const std::string& p, const std::string& b) {
    std::ofstream(p, std::ios::binary) << b;
  };

  // A PNG slice of the signature and random bytes: ITK's PNG reader aborted the process.
  const std::string png = dir.file("png");
  writeImageStack(v, png, StackFormat::PngSlices);
  std::mt19937 rng(5);
  std::string junk("\x89PNG\r\n\x1a\n", 8);
  for (int q = 0; q < 100; ++q) junk += static_cast<char>(rng() & 0xff);
  const std::string slice = dir.file("png/slice_0003.png");
  write(slice, junk);
  expectRefusal(read(png), slice, "image", "cannot be read as an image");

  // A NIfTI cut in half: ITK zero-filled the missing voxels.
  writeImageStack(v, dir.file("whole.nii"), StackFormat::Nifti);
  const std::string whole = bytesOf(dir.file("whole.nii"));
  write(dir.file("cut.nii"), whole.substr(0, whole.size() / 2));
  const std::size_t voxels = static_cast<std::size_t>(kSize[0]) * kSize[1] * kSize[2];
  expectRefusal(read(dir.file("cut.nii")), dir.file("cut.nii"), "image",
                "truncated: the header declares " + std::to_string(voxels) + " bytes of voxels");

  // pixdim[1], the voxel size along x (bytes 80-83 of the header), 0: no voxel size, unless
  // pixel_size gives it.
  std::string zero = whole;
  const float nothing = 0.0f;
  std::memcpy(zero.data() + 80, &nothing, 4);
  write(dir.file("zero.nii"), zero);
  ImagePackingOptions o = options(dir.file("zero.nii"), 0.0);
  expectRefusal([&] { packingFromStack(o); }, dir.file("zero.nii"), "pixel_size",
                "states a voxel size (pixdim) of");
  o.pixelSize = kVoxel;
  EXPECT_EQ(packingFromStack(o).particles.size(), k.spheres.size());

  // A multi-page TIFF cut in half is a damaged stack, not the 2D section of its first page.
  writeImageStack(v, dir.file("whole.tif"), StackFormat::MultiPageTiff);
  const std::string tiff = bytesOf(dir.file("whole.tif"));
  write(dir.file("cut.tif"), tiff.substr(0, tiff.size() / 2));
  EXPECT_TRUE(isImageStack(dir.file("cut.tif")));
  expectRefusal(read(dir.file("cut.tif")), dir.file("cut.tif"), "image", "truncated");

  // A DICOM slice cut short: GDCM kept the declared length.
  const std::string dicom = dir.file("dicom");
  writeImageStack(v, dicom, StackFormat::DicomSeries);
  const std::string cutSlice = dir.file("dicom/slice_0005.dcm");
  const std::string sliceBytes = bytesOf(cutSlice);
  write(cutSlice, sliceBytes.substr(0, sliceBytes.size() - 100));
  expectRefusal(read(dicom), cutSlice, "image", "truncated");
}

// What lbdem writes for a 3D image packing reads back as a 3D particle file.
TEST(StackPacking, ParticleFileReadsBack) {
  TempDir dir;
  const KnownStack& k = knownStack();
  const ImagePacking found =
      packingFromVolume(renderSpheres(k.spheres, kVoxel, kSize), options("clean stack"));
  const std::string csv = dir.file("packing.csv");
  writeParticleFile(csv, found.particles, 3);
  const auto back = readParticleFile(csv, 3);
  ASSERT_EQ(back.size(), found.particles.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_NEAR(back[i].z, found.particles[i].z, 1e-12);
    EXPECT_NEAR(back[i].radius, found.particles[i].radius, 1e-12);
  }
}

// A 3D case whose bed comes from a scan: the 15 spheres of cases/fixed_bed3d.toml rendered at
// 0.1 mm, blurred and noisy, as a NIfTI volume, and the case run with packing.source = "image"
// (the voxel size from the header) for a few steps. The bed it runs on is the file's: the same
// spheres within a quarter of a voxel (as above), and the porosity it reports is that of the
// spheres within the bound those radius errors allow (3 x 0.25 voxel / 1.2 mm of the solid
// fraction, under 0.005).
TEST(StackPacking, FixedBedCaseFromAStack) {
  TempDir dir;
  const std::string cases = std::string(LBDEM_SOURCE_DIR) + "/cases/";
  const auto truth = readParticleFile(cases + "fixed_bed3d_particles.csv", 3);
  constexpr double voxel = 1e-4;
  const GreyVolume stack = blurAndNoise(renderSpheres(truth, voxel, {80, 80, 160}), 1.0, 0.05);
  const std::string nifti = dir.file("scan.nii.gz");
  writeImageStack(stack, nifti, StackFormat::Nifti);

  std::ifstream in(cases + "fixed_bed3d.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string fileLine = "file = \"fixed_bed3d_particles.csv\"";
  ASSERT_NE(text.find(fileLine), std::string::npos);
  text.replace(text.find(fileLine), fileLine.size(), "");
  text += "\n[packing]\nsource = \"image\"\nimage = \"" + nifti + "\"\n";
  std::ofstream(dir.file("case.toml")) << text;
  Simulation sim(loadCase(dir.file("case.toml"), {"run.end_time=0.05"}), MPI_COMM_SELF);
  RunOptions o;
  o.outDir = dir.file("out");
  o.quiet = true;
  sim.run(o);

  std::ifstream summaryFile(fs::path(o.outDir) / "summary.json");
  const auto summary = nlohmann::json::parse(summaryFile)["packing"];
  EXPECT_EQ(summary["source"], "image");
  EXPECT_EQ(summary["particles"], 15);
  const auto bed = readParticleFile((fs::path(o.outDir) / "packing.csv").string(), 3);
  ImagePacking found;
  found.particles = bed;
  const Errors e = compare(truth, found, "fixed_bed3d's packing.csv from a NIfTI scan", voxel);
  EXPECT_LT(e.maxCentre, 0.25);
  EXPECT_LT(e.maxRadius, 0.25);
  const double n = bedPorosity3D(truth, 1.0, 0.008, 0.008, 0.016, std::nullopt);
  std::printf("porosity: %.5f from the scan, %.5f of the file's spheres\n",
              summary["porosity_contact"].get<double>(), n);
  EXPECT_NEAR(summary["porosity_contact"].get<double>(), n, 0.005);
}

// A bed as LIGGGHTS pours it (cases/column3d.toml: 420 beads of 8-12 mm in the 60 mm cylinder,
// contacts everywhere, pressed into each other by a few % of a radius), rendered at the 0.3 mm
// the paper's lattice has, blurred and noisy: a scan of the real column. Every bead comes back,
// one to one, within the quarter voxel of the blurred stacks above.
TEST(StackPacking, PouredColumnAtThePapersSpacing) {
  const auto truth =
      readParticleFile(std::string(LBDEM_SOURCE_DIR) + "/tests/coupling/data/column3d_pour.csv", 3);
  ASSERT_EQ(truth.size(), 420u);
  constexpr double voxel = 3e-4;
  double top = 0;
  for (const auto& p : truth) top = std::max(top, p.z + p.radius);
  const std::array<int, 3> size = {208, 208, static_cast<int>(std::ceil(top / voxel)) + 2};
  const GreyVolume scan = blurAndNoise(renderSpheres(truth, voxel, size), 1.0, 0.05);
  const ImagePacking found = packingFromVolume(scan, options("poured column"));
  const Errors e = compare(truth, found, "poured column, 0.3 mm", voxel);
  EXPECT_LT(e.maxCentre, 0.25);
  EXPECT_LT(e.maxRadius, 0.25);
  EXPECT_FALSE(found.inverted);
}
