// Spheres from a 3D image stack. Outline (lengths in units of the smallest voxel spacing h;
// voxel (i, j, k) has its centre at ((i + 1/2) w_x, (j + 1/2) w_y, (k + 1/2) w_z), w = s / h):
//  1. read the stack (image_stack.cpp) and flip it so that the solid is bright;
//  2. binarise at the given level or at Otsu's (image_reader.h);
//  3. fill the holes of the solid and remove the specks of it (6-connected components of the
//     other phase, or of the solid, that do not touch the stack's faces and have at most
//     kMaxSpeckVolume voxels), then the exact Euclidean distance transform of the solid
//     (squared distances from each voxel centre to the nearest pore voxel centre, by the
//     separable lower-envelope algorithm of Felzenszwalb and Huttenlocher, axis by axis with the
//     spacing's weights; no pore is assumed outside the stack);
//  4. candidates: the local maxima of the distance map over its 26 neighbours (within a plateau
//     tolerance), radius = distance + kDistanceBias;
//  5. non-maximum suppression: largest first, a candidate whose centre lies inside an accepted
//     sphere, or within half its own radius of it, is dropped;
//  6. refinement: the boundary of the solid at sub-voxel precision (on each voxel face between
//     a solid and a pore voxel, where the linear interpolation of the levels crosses the
//     threshold) is shared out among the spheres (nearest surface, facing out), and each sphere
//     is replaced by the least-squares sphere through its points (ball_fit.h), necks and
//     neighbours' points trimmed; then a last suppression, and spheres whose centre lies outside
//     the stack are dropped.
// The same steps as the disks of a section (image_packing.cpp), which OpenCV's 2D tools do there.
// The voxel-level maps of steps 3, 4 and 6 (specks, distance map, maxima, boundary points) are in
// voxel_maps.cpp; this file works on the spheres.

#include "stack_packing.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>

#include "ball_fit.h"
#include "case_config.h"
#include "image_reader.h"
#include "voxel_maps.h"

namespace lbdem::coupling {

namespace {

using detail::VoxelGrid;
using Point = detail::BallPoint<3>;
using Vec3 = std::array<double, 3>;

// Start radius = distance value + bias: the distance runs from the peak voxel's centre to the
// nearest pore voxel's centre, just outside the sphere, and the peak is up to sqrt(3)/2 voxel
// off the centre; as in 2D (image_packing.cpp) the two nearly cancel, and the fit of step 6
// removes what is left.
constexpr double kDistanceBias = 0.3;
// [voxels]: enclosed components of the other phase up to this volume are noise. The pores of a
// bed of spheres are connected in 3D, and a speck of noise is a voxel or a few.
constexpr std::size_t kMaxSpeckVolume = 27;
constexpr double kPlateauTolerance = 0.1;  // [h]: maxima within this of their neighbours

struct Sphere {
  Vec3 c{};
  double r = 0;
  double score = 0;    // ordering for the suppression: the radius
  std::size_t at = 0;  // the voxel it came from (a tie-break, so the order does not depend on
                       // the threads)
};

[[noreturn]] void refuse(const std::string& file, const std::string& key,
                         const std::string& message) {
  throw InputError(file, key, message);
}

std::string show(double v) { return fmt::format("{:.6g}", v); }

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Buckets of spheres by the cells their grown bounding boxes touch.
class SphereGrid {
 public:
  SphereGrid(const std::vector<Sphere>& spheres, double grow, const Vec3& extent) {
    double rmax = 1;
    for (const auto& s : spheres) rmax = std::max(rmax, s.r + grow);
    cell_ = 2 * rmax;
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell_)));
    cells_.resize(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]);
    for (std::size_t q = 0; q < spheres.size(); ++q) {
      const auto& s = spheres[q];
      std::array<int, 3> lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        lo[a] = clamp(a, static_cast<int>(std::floor((s.c[a] - s.r - grow) / cell_)));
        hi[a] = clamp(a, static_cast<int>(std::floor((s.c[a] + s.r + grow) / cell_)));
      }
      for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i)
            cells_[(static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i].push_back(
                static_cast<int>(q));
    }
  }
  const std::vector<int>& near(const Vec3& p) const {
    const int i = clamp(0, static_cast<int>(std::floor(p[0] / cell_)));
    const int j = clamp(1, static_cast<int>(std::floor(p[1] / cell_)));
    const int k = clamp(2, static_cast<int>(std::floor(p[2] / cell_)));
    return cells_[(static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i];
  }

 private:
  int clamp(int a, int i) const { return std::clamp(i, 0, n_[a] - 1); }
  double cell_ = 1;
  std::array<int, 3> n_{1, 1, 1};
  std::vector<std::vector<int>> cells_;
};

// Largest first; a sphere whose centre lies inside an accepted one, or less than half its own
// radius outside it, is dropped.
std::vector<Sphere> suppress(std::vector<Sphere> spheres, double minRadius, const Vec3& extent) {
  spheres.erase(std::remove_if(spheres.begin(), spheres.end(),
                               [&](const Sphere& s) { return s.r < minRadius; }),
                spheres.end());
  std::sort(spheres.begin(), spheres.end(), [](const Sphere& a, const Sphere& b) {
    return a.score != b.score ? a.score > b.score : a.at < b.at;
  });
  double rmax = 1;
  for (const auto& s : spheres) rmax = std::max(rmax, s.r);
  // A sphere is dropped within 1.5 rmax of an accepted centre: the neighbouring cells suffice.
  const double cell = 2 * rmax;
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell))) + 2;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
  const auto cellOf = [&](const Vec3& c) {
    std::array<int, 3> q{};
    for (int a = 0; a < 3; ++a)
      q[a] = std::clamp(static_cast<int>(std::floor(c[a] / cell)) + 1, 0, n[a] - 1);
    return q;
  };
  std::vector<Sphere> kept;
  for (const auto& s : spheres) {
    const auto q = cellOf(s.c);
    bool inside = false;
    for (int k = std::max(0, q[2] - 1); k <= std::min(n[2] - 1, q[2] + 1) && !inside; ++k)
      for (int j = std::max(0, q[1] - 1); j <= std::min(n[1] - 1, q[1] + 1) && !inside; ++j)
        for (int i = std::max(0, q[0] - 1); i <= std::min(n[0] - 1, q[0] + 1) && !inside; ++i)
          for (int m : cells[(static_cast<std::size_t>(k) * n[1] + j) * n[0] + i])
            if (dist(s.c, kept[m].c) < kept[m].r + 0.5 * s.r) {
              inside = true;
              break;
            }
    if (inside) continue;
    cells[(static_cast<std::size_t>(q[2]) * n[1] + q[1]) * n[0] + q[0]].push_back(
        static_cast<int>(kept.size()));
    kept.push_back(s);
  }
  return kept;
}

// The sphere a boundary point belongs to: the one whose surface is nearest to it, within that
// sphere's gate (|distance - r| < gate(q)), seen from the side facing out; -1 for none.
// residual: |distance - r| to that sphere.
template <class Gate>
int nearestSphere(const Point& p, const std::vector<Sphere>& spheres, const SphereGrid& grid,
                  Gate gate, double& residual) {
  int best = -1;
  residual = std::numeric_limits<double>::infinity();
  for (int q : grid.near(p.p)) {
    const auto& s = spheres[q];
    const double d = dist(p.p, s.c);
    const double res = std::abs(d - s.r);
    const double facing =
        (p.p[0] - s.c[0]) * p.n[0] + (p.p[1] - s.c[1]) * p.n[1] + (p.p[2] - s.c[2]) * p.n[2];
    if (res >= gate(q) || facing <= 0.2 * d) continue;
    if (res < residual) {
      residual = res;
      best = q;
    }
  }
  return best;
}

// Shares out the boundary points among the spheres and refits each one (two passes, the second
// with gates from the first's spread).
std::vector<Sphere> refine(const std::vector<Sphere>& spheres, const std::vector<Point>& pts,
                           const Vec3& extent) {
  std::vector<Sphere> current = spheres;
  std::vector<double> gate(spheres.size());
  for (std::size_t q = 0; q < spheres.size(); ++q) gate[q] = std::max(2.0, 0.25 * spheres[q].r);
  for (int pass = 0; pass < 2; ++pass) {
    double grow = 0;
    for (double x : gate) grow = std::max(grow, x);
    const SphereGrid grid(current, grow, extent);
    std::vector<int> owner(pts.size());
#pragma omp parallel for schedule(static)
    for (std::size_t m = 0; m < pts.size(); ++m) {
      double res = 0;
      owner[m] = nearestSphere(
          pts[m], current, grid, [&](int q) { return gate[q]; }, res);
    }
    std::vector<std::vector<Point>> own(current.size());
    for (std::size_t m = 0; m < pts.size(); ++m)
      if (owner[m] >= 0) own[static_cast<std::size_t>(owner[m])].push_back(pts[m]);
#pragma omp parallel for schedule(dynamic)
    for (std::size_t q = 0; q < current.size(); ++q) {
      // A failed fit keeps what there was: the candidate, or the first pass's fit.
      detail::Ball<3> start;
      start.c = current[q].c;
      start.r = current[q].r;
      const detail::BallFitResult<3> f = detail::robustBallFit<3>(own[q], start);
      if (f.ok) {
        current[q].c = f.ball.c;
        current[q].r = f.ball.r;
        gate[q] = std::max(0.75, 4 * f.sigma);
      }
    }
  }
  return current;
}

// The fit of each sphere (fitOfResiduals, in voxels of h) from the boundary points nearest to its
// surface (|distance - r| < r / 2, facing out).
std::vector<DiskFit> fitQuality(const std::vector<Sphere>& spheres, const std::vector<Point>& pts,
                                double unit, const Vec3& extent) {
  double grow = 0;
  for (const auto& s : spheres) grow = std::max(grow, 0.5 * s.r);
  const SphereGrid grid(spheres, grow, extent);
  std::vector<std::vector<double>> res(spheres.size());
  for (const auto& p : pts) {
    double residual = 0;
    const int best = nearestSphere(
        p, spheres, grid, [&](int q) { return 0.5 * spheres[q].r; }, residual);
    if (best >= 0) res[static_cast<std::size_t>(best)].push_back(residual);
  }
  std::vector<DiskFit> fits(spheres.size());
  for (std::size_t q = 0; q < spheres.size(); ++q)
    fits[q] = fitOfResiduals(res[q], spheres[q].r, unit);
  return fits;
}

// Solid voxels whose centre lies in a sphere, over all solid voxels.
double coverage(const std::vector<Sphere>& spheres, const std::vector<std::uint8_t>& mask,
                const VoxelGrid& g) {
  std::vector<std::uint8_t> in(mask.size(), 0);
  for (const auto& s : spheres) {
    std::array<int, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, static_cast<int>(std::floor((s.c[a] - s.r) / g.w[a])));
      hi[a] = std::min(g.n[a] - 1, static_cast<int>(std::ceil((s.c[a] + s.r) / g.w[a])));
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i)
          if (dist(g.centre(i, j, k), s.c) < s.r) in[g.index(i, j, k)] = 1;
  }
  std::size_t solid = 0, covered = 0;
  for (std::size_t v = 0; v < mask.size(); ++v) {
    solid += mask[v];
    covered += mask[v] & in[v];
  }
  return solid > 0 ? static_cast<double>(covered) / static_cast<double>(solid) : 0.0;
}

void checkOptions(const ImagePackingOptions& o) {
  if (!(o.pixelSize >= 0) || !std::isfinite(o.pixelSize))
    refuse(o.image, "pixel_size",
           fmt::format("the voxel size must be > 0 [m] (or left out for the stack's own), got {}",
                       show(o.pixelSize)));
  if (o.threshold && !(*o.threshold >= 0 && *o.threshold <= 1))
    refuse(o.image, "threshold",
           fmt::format("the threshold is a grey level in [0, 1] of the full scale, got {}",
                       show(*o.threshold)));
  if (!(o.minRadius >= 0) || !std::isfinite(o.minRadius))
    refuse(o.image, "min_radius",
           fmt::format("the minimum radius must be >= 0 [m], got {}", show(o.minRadius)));
  if (o.method != ImageMethod::Distance)
    refuse(o.image, "method",
           fmt::format("\"{}\" finds circles in a 2D section; the spheres of a stack are found "
                       "on its distance map (\"distance\")",
                       choiceName(o.method)));
}

void addWarnings(ImagePacking& out, const std::vector<Sphere>& spheres,
                 const ImagePackingOptions& o) {
  const std::string side = o.solidIsDark ? "dark" : "bright";
  const auto poorFits = static_cast<std::size_t>(
      std::count_if(out.fits.begin(), out.fits.end(), [](const DiskFit& f) { return f.poor; }));
  out.inverted = out.diskCoverage < kPolarityCoverage ||
                 (out.solidFraction > kPolaritySolidFraction && 2 * poorFits >= spheres.size());
  if (out.inverted) {
    out.warnings.push_back(fmt::format(
        "{}: image: the polarity looks inverted: the {} spheres cover {:.0f} % of the {} phase "
        "taken for solid (solid fraction {:.2f}), {} of them fit poorly; if the particles are "
        "the {} phase, {}",
        o.image, spheres.size(), 100 * out.diskCoverage, side, out.solidFraction, poorFits,
        o.solidIsDark ? "bright" : "dark",
        o.solidIsDark ? "leave out --solid-dark (packing.solid_is_dark = false)"
                      : "give --solid-dark (packing.solid_is_dark = true)"));
  }
  int poor = 0;
  for (std::size_t q = 0; q < spheres.size(); ++q) {
    const DiskFit& f = out.fits[q];
    if (!f.poor || ++poor > 10) continue;
    const Sphere& s = spheres[q];
    out.warnings.push_back(fmt::format(
        "{}: image: sphere {} at ({:.1f}, {:.1f}, {:.1f}) voxels of radius {:.1f} fits its "
        "boundary poorly: RMS residual {:.2f} voxels ({:.3g} m, {:.0f} % of the radius; above "
        "{:.0f} % and {} voxel is poor)",
        o.image, q + 1, s.c[0], s.c[1], s.c[2], s.r, f.residualPx, f.residual,
        100 * f.residualPx / s.r, 100 * kPoorFitFraction, kPoorFitFloor));
  }
  if (poor > 10)
    out.warnings.push_back(
        fmt::format("{}: image: {} more spheres fit their boundary poorly", o.image, poor - 10));
}

}  // namespace

std::array<double, 3> stackSpacing(const GreyVolume& v, const ImagePackingOptions& o,
                                   std::vector<std::string>& warnings) {
  const bool header = v.spacing[0] > 0 && v.spacing[1] > 0 && v.spacing[2] > 0;
  if (o.pixelSize > 0) {
    if (header) {
      for (int a = 0; a < 3; ++a)
        if (std::abs(v.spacing[a] - o.pixelSize) > 1e-3 * o.pixelSize) {
          warnings.push_back(fmt::format(
              "{}: image: the voxel size given, {} m, is used; the {} header states {} x {} x {} "
              "m",
              o.image, show(o.pixelSize), v.format, show(v.spacing[0]), show(v.spacing[1]),
              show(v.spacing[2])));
          break;
        }
    }
    return {o.pixelSize, o.pixelSize, o.pixelSize};
  }
  if (!header && !v.spacingIssue.empty())
    refuse(o.image, "pixel_size",
           fmt::format("{}: give the voxel size (packing.pixel_size, or --pixel-size), in "
                       "metres",
                       v.spacingIssue));
  if (!header)
    refuse(o.image, "pixel_size",
           fmt::format("the stack ({}) states no voxel size: give it (packing.pixel_size, or "
                       "--pixel-size), in metres",
                       v.format));
  return v.spacing;
}

double stackSolidLevel(const std::vector<float>& s, const ImagePackingOptions& o) {
  if (o.threshold) return o.solidIsDark ? 1 - *o.threshold : *o.threshold;
  const auto [loIt, hiIt] = std::minmax_element(s.begin(), s.end());
  const double lo = *loIt, hi = *hiIt;
  if (hi - lo <= 1e-9)
    refuse(o.image, "image",
           fmt::format("empty after thresholding: the stack is uniform (grey level {}), no "
                       "solid to find",
                       show(o.solidIsDark ? 1 - lo : lo)));
  // Otsu on a 1 x N view of the levels (N is under kMaxStackVoxels, within an int).
  const cv::Mat view(1, static_cast<int>(s.size()), CV_32F, const_cast<float*>(s.data()));
  return detail::otsuLevel(view, lo, hi);
}

ImagePacking packingFromStack(const ImagePackingOptions& o) {
  checkOptions(o);
  return packingFromVolume(readImageStack(o.image), o);
}

ImagePacking packingFromVolume(GreyVolume volume, const ImagePackingOptions& o) {
  checkOptions(o);
  const std::string& file = o.image;
  ImagePacking out;
  const Vec3 spacing = stackSpacing(volume, o, out.warnings);
  const double h = std::min({spacing[0], spacing[1], spacing[2]});
  VoxelGrid g;
  g.n = volume.size;
  for (int a = 0; a < 3; ++a) g.w[a] = spacing[a] / h;
  out.width = g.n[0];
  out.height = g.n[1];
  out.depth = g.n[2];
  out.voxelUnit = h;

  // Solid bright.
  std::vector<float>& s = volume.grey;
  if (o.solidIsDark)
    for (auto& x : s) x = 1.0f - x;
  const auto [loIt, hiIt] = std::minmax_element(s.begin(), s.end());
  const double lo = *loIt, hi = *hiIt;
  const bool twoLevel =
      std::all_of(s.begin(), s.end(), [&](float x) { return x == lo || x == hi; });
  const double level = stackSolidLevel(s, o);
  out.threshold = o.solidIsDark ? 1 - level : level;

  std::vector<std::uint8_t> mask(s.size());
  std::size_t solid = 0;
  for (std::size_t v = 0; v < s.size(); ++v) {
    mask[v] = s[v] > level ? 1 : 0;
    solid += mask[v];
  }
  out.solidFraction = static_cast<double>(solid) / static_cast<double>(s.size());
  const std::string side = o.solidIsDark ? "darker" : "brighter";
  if (solid == 0)
    refuse(file, "image",
           fmt::format("empty after thresholding: no voxel is {} than the threshold {} (no solid)",
                       side, show(out.threshold)));
  if (solid == s.size())
    refuse(file, "image",
           fmt::format("empty after thresholding: every voxel is {} than the threshold {} (all "
                       "solid, no pore)",
                       side, show(out.threshold)));

  out.holesFilled = detail::removeSpecks(mask, g, 0, kMaxSpeckVolume);
  detail::removeSpecks(mask, g, 1, kMaxSpeckVolume);
  const std::vector<float> d = detail::distanceMap(mask, g);

  const double minRadius = o.minRadius > 0 ? o.minRadius / h : 2.0;
  const Vec3 extent = g.extent();
  std::vector<Sphere> candidates;  // radius = distance + bias
  for (const auto& m : detail::localMaxima(d, g, minRadius - kDistanceBias, kPlateauTolerance))
    candidates.push_back({m.c, m.distance + kDistanceBias, m.distance + kDistanceBias, m.at});
  std::vector<Sphere> spheres = suppress(candidates, minRadius, extent);
  const std::vector<Point> boundary = detail::boundaryPoints(s, mask, g, level, twoLevel);
  if (!spheres.empty()) {
    spheres = refine(spheres, boundary, extent);
    for (auto& x : spheres) x.score = x.r;
    spheres = suppress(spheres, minRadius, extent);
    // A sphere cut by the stack's faces may be fitted with its centre just outside: less than
    // half of it was imaged, and a centre outside lies outside the domain. Dropped.
    spheres.erase(std::remove_if(spheres.begin(), spheres.end(),
                                 [&](const Sphere& x) {
                                   for (int a = 0; a < 3; ++a)
                                     if (!(x.c[a] >= 0 && x.c[a] <= extent[a])) return true;
                                   return false;
                                 }),
                  spheres.end());
  }
  if (spheres.empty())
    refuse(file, "image",
           fmt::format("no spheres found (smallest radius {} voxels)", show(minRadius)));

  long id = 0;
  for (const auto& x : spheres) {
    Particle p;
    p.id = ++id;
    p.x = x.c[0] * h;
    p.y = x.c[1] * h;
    p.z = x.c[2] * h;
    p.radius = x.r * h;
    out.particles.push_back(p);
  }
  out.fits = fitQuality(spheres, boundary, h, extent);
  out.diskCoverage = coverage(spheres, mask, g);
  addWarnings(out, spheres, o);
  return out;
}

}  // namespace lbdem::coupling
