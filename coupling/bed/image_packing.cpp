// Disks from an image of a packed section. Outline (pixel units, image coordinates: pixel
// (i, j) has its centre at (i + 1/2, j + 1/2), rows top-down):
//  1. read, convert to grey in [0, 1] of the full scale, flip so that the solid is bright;
//  2. binarise at the given level or at Otsu's (the middle of the empty stretch of grey levels
//     that separates Otsu's two classes, so a binary image splits half-way);
//  3. fill the holes of the solid (enclosed background components of at most kMaxHoleArea
//     pixels), clean specks (opening with a 3x3 cross), Euclidean distance transform;
//  4. candidates: the "distance" method takes the local maxima of the distance map (a 3x3
//     maximum filter with a plateau tolerance; a plateau counts once, at its centroid), radius
//     = distance value + bias (below); the "hough" method takes cv::HoughCircles (gradient
//     method) on the blurred grey image, for radii from 3/4 of the smallest distance-map disk
//     (or the minimum radius) to 1.2 times the largest distance value; a circle is kept where
//     the centre is well inside the solid (radius at most what the distance map allows);
//  5. non-maximum suppression: largest first, a candidate whose centre lies inside an accepted
//     disk, or within half its own radius of it, is dropped;
//  6. refinement: the boundary of the binarised image at sub-pixel precision (the level crossing
//     on each pixel edge between a solid and a background pixel, linearly interpolated; half-way
//     for a two-level image) is shared out among the disks (nearest circle, outward facing),
//     and each disk is replaced by the least-squares circle through its boundary points (Kasa's
//     algebraic fit, then Gauss-Newton on the geometric distances, with outliers such as the
//     necks between touching disks trimmed). The fit is kept when it has enough points around
//     enough of the circle and stays near its start; then a last suppression pass.
// Elsewhere: the reading, decoding and Otsu's level of steps 1-2 in image_reader.cpp, the
// circle fit of step 6 in circle_fit.cpp, renderPacking in render_packing.cpp.
//
// Bias of the distance-map radius. cv::distanceTransform gives, at a solid pixel, the distance
// from its centre to the nearest background pixel centre. A disk of radius R (in pixels) is
// binarised into the pixels whose centres lie inside it, so the nearest background centre to
// the disk centre c is just outside the circle: at distance R + e, with e >= 0 small (the
// closest of many outside centres). The peak pixel p, though, is off c by up to sqrt(2)/2 px,
// and the distance map is a cone about c: d(p) ~ R + e - |p - c|, where |p - c| is 0.38 px on
// average for centres placed uniformly within a pixel. Measured over 2000 disks of 8-20 px at
// random sub-pixel centres, binarised by pixel centre or by area coverage >= 1/2: R - d(p) =
// 0.29 px on average (standard deviation 0.15, range -0.27 to 0.66). So R ~ d(p) + 0.29: the half
// pixel of the pixel-edge convention would overestimate here, as the distance runs to the next
// background centre, not to the edge of the solid. The sub-pixel fit of step 6 removes the
// residual error; the corrected distance radius is what is kept where no fit is possible.

#include "image_packing.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "case_config.h"
#include "circle_fit.h"
#include "image_reader.h"

namespace lbdem::coupling {

namespace {

constexpr double kDistanceBias = 0.29;     // R = distance value + bias [px], see above
constexpr double kPlateauTolerance = 0.1;  // [px]: maxima within this of the 3x3 maximum
constexpr double kResidualCutMin = 1.0;    // [px]: boundary points nearer count in a residual
// [px]: background components enclosed by solid up to this area are holes, filled (step 3).
// Noise makes holes of a pixel or two; the pore between three touching disks of radius r has
// (sqrt(3) - pi / 2) r^2 = 0.16 r^2 pixels, over 9 for r of 8 px or more.
constexpr int kMaxHoleArea = 9;

using detail::EdgePoint;

// A candidate or fitted disk: centre (image coordinates) and radius [px], with a score.
struct Disk : detail::Circle {
  double score = 0;  // ordering for the suppression: radius (distance) or votes (Hough)
};

[[noreturn]] void refuse(const std::string& file, const std::string& key,
                         const std::string& message) {
  throw InputError(file, key, message);
}

// Buckets of disks by the cells their (grown) bounding boxes touch.
class DiskGrid {
 public:
  DiskGrid(const std::vector<Disk>& disks, double grow, int width, int height) {
    double rmax = 1;
    for (const auto& d : disks) rmax = std::max(rmax, d.r + grow);
    cell_ = 2 * rmax;
    nx_ = std::max(1, static_cast<int>(std::ceil(width / cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil(height / cell_)));
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
    for (std::size_t k = 0; k < disks.size(); ++k) {
      const auto& d = disks[k];
      const int i0 = clampX(static_cast<int>(std::floor((d.u - d.r - grow) / cell_)));
      const int i1 = clampX(static_cast<int>(std::floor((d.u + d.r + grow) / cell_)));
      const int j0 = clampY(static_cast<int>(std::floor((d.v - d.r - grow) / cell_)));
      const int j1 = clampY(static_cast<int>(std::floor((d.v + d.r + grow) / cell_)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          cells_[static_cast<std::size_t>(j) * nx_ + i].push_back(static_cast<int>(k));
    }
  }
  const std::vector<int>& near(double u, double v) const {
    const int i = clampX(static_cast<int>(std::floor(u / cell_)));
    const int j = clampY(static_cast<int>(std::floor(v / cell_)));
    return cells_[static_cast<std::size_t>(j) * nx_ + i];
  }

 private:
  int clampX(int i) const { return std::clamp(i, 0, nx_ - 1); }
  int clampY(int j) const { return std::clamp(j, 0, ny_ - 1); }
  double cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
};

// Largest score first; a disk whose centre lies inside an accepted one, or less than half its own
// radius outside it (deep in it: a spurious peak in a filled pore at a contact of three disks,
// or a second Hough circle on the same disk), is dropped.
std::vector<Disk> suppress(std::vector<Disk> disks, double minRadius, int width, int height) {
  disks.erase(
      std::remove_if(disks.begin(), disks.end(), [&](const Disk& d) { return d.r < minRadius; }),
      disks.end());
  std::stable_sort(disks.begin(), disks.end(),
                   [](const Disk& a, const Disk& b) { return a.score > b.score; });
  std::vector<Disk> kept;
  // Accepted disks are few per neighbourhood: bucket them as they come.
  double rmax = 1;
  for (const auto& d : disks) rmax = std::max(rmax, d.r);
  const double cell = 2 * rmax;
  const int nx = std::max(1, static_cast<int>(std::ceil(width / cell))) + 2;
  const int ny = std::max(1, static_cast<int>(std::ceil(height / cell))) + 2;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx) * ny);
  auto cellOf = [&](double u, double v) {
    const int i = std::clamp(static_cast<int>(std::floor(u / cell)) + 1, 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor(v / cell)) + 1, 0, ny - 1);
    return std::pair<int, int>(i, j);
  };
  for (const auto& d : disks) {
    const auto [ci, cj] = cellOf(d.u, d.v);
    bool inside = false;
    for (int j = std::max(0, cj - 1); j <= std::min(ny - 1, cj + 1) && !inside; ++j)
      for (int i = std::max(0, ci - 1); i <= std::min(nx - 1, ci + 1) && !inside; ++i)
        for (int k : cells[static_cast<std::size_t>(j) * nx + i])
          if (std::hypot(d.u - kept[k].u, d.v - kept[k].v) < kept[k].r + 0.5 * d.r) {
            inside = true;
            break;
          }
    if (inside) continue;
    cells[static_cast<std::size_t>(cj) * nx + ci].push_back(static_cast<int>(kept.size()));
    kept.push_back(d);
  }
  return kept;
}

// The boundary of the solid (the mask of s > level, holes filled) at sub-pixel precision: one
// point on each pixel edge between a solid and a background pixel (4-neighbours), where the
// linear interpolation of s crosses the level (half-way for a two-level image).
std::vector<EdgePoint> boundaryPoints(const cv::Mat& s, const cv::Mat& solid, double level,
                                      bool twoLevel) {
  std::vector<EdgePoint> pts;
  auto add = [&](int ip, int jp, int iq, int jq) {
    const double sp = s.at<float>(jp, ip), sq = s.at<float>(jq, iq);
    const bool solidP = solid.at<uchar>(jp, ip) != 0, solidQ = solid.at<uchar>(jq, iq) != 0;
    if (solidP == solidQ) return;
    if (!solidP) {
      std::swap(ip, iq);
      std::swap(jp, jq);
    }
    const double a = solidP ? sp : sq, b = solidP ? sq : sp;  // solid, background values
    double t = twoLevel ? 0.5 : (a - level) / (a - b);
    t = std::clamp(t, 0.0, 1.0);
    const double du = iq - ip, dv = jq - jp;
    pts.push_back({ip + 0.5 + t * du, jp + 0.5 + t * dv, du, dv});
  };
  for (int j = 0; j < s.rows; ++j) {
    for (int i = 0; i < s.cols; ++i) {
      if (i + 1 < s.cols) add(i, j, i + 1, j);
      if (j + 1 < s.rows) add(i, j, i, j + 1);
    }
  }
  return pts;
}

// The disk a boundary point belongs to: the one whose circle is nearest to it, within that disk's
// gate (|distance - r| < gate(k)), seen from the side facing out; -1 for none. residual:
// |distance - r| to that disk.
template <class Gate>
int nearestDisk(const EdgePoint& p, const std::vector<Disk>& disks, const DiskGrid& grid, Gate gate,
                double& residual) {
  int best = -1;
  residual = std::numeric_limits<double>::infinity();
  for (int k : grid.near(p.u, p.v)) {
    const auto& d = disks[k];
    const double du = p.u - d.u, dv = p.v - d.v, dist = std::hypot(du, dv);
    const double res = std::abs(dist - d.r);
    if (res >= gate(k) || du * p.nu + dv * p.nv <= 0.2 * dist) continue;
    if (res < residual) {
      residual = res;
      best = k;
    }
  }
  return best;
}

// Shares out the boundary points among the disks and refits each one.
std::vector<Disk> refine(const std::vector<Disk>& disks, const std::vector<EdgePoint>& pts,
                         int width, int height) {
  std::vector<Disk> current = disks;
  std::vector<double> gate(disks.size());
  for (std::size_t k = 0; k < disks.size(); ++k) gate[k] = std::max(2.0, 0.25 * disks[k].r);
  for (int pass = 0; pass < 2; ++pass) {
    double grow = 0;
    for (double g : gate) grow = std::max(grow, g);
    const DiskGrid grid(current, grow, width, height);
    std::vector<std::vector<EdgePoint>> own(current.size());
    for (const auto& p : pts) {
      double res = 0;
      const int best = nearestDisk(
          p, current, grid, [&](int k) { return gate[k]; }, res);
      if (best >= 0) own[best].push_back(p);
    }
    for (std::size_t k = 0; k < current.size(); ++k) {
      // A failed fit keeps what there was: the candidate, or the first pass's fit.
      const detail::FitResult f = detail::robustFit(own[k], current[k]);
      if (f.ok) {
        static_cast<detail::Circle&>(current[k]) = f.circle;  // the score stays
        gate[k] = std::max(0.75, 4 * f.sigma);
      }
    }
  }
  return current;
}

// Fills the holes of the solid in mask (CV_8U, 0 or 255): the background components
// (8-connected) that do not touch the image's edge and have at most kMaxHoleArea pixels, such as
// a noisy pixel inside a disk, which would pull the distance map's peak away from its centre.
// The pores enclosed by touching disks are larger. Returns the number of holes filled.
int fillHoles(cv::Mat& mask) {
  const cv::Mat background = mask == 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(background, labels, stats, centroids, 8, CV_32S);
  std::vector<uchar> fill(static_cast<std::size_t>(std::max(n, 1)), 0);
  int holes = 0;
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    const bool edge = x == 0 || y == 0 || x + w == mask.cols || y + h == mask.rows;
    if (!edge && stats.at<int>(l, cv::CC_STAT_AREA) <= kMaxHoleArea) {
      fill[l] = 1;
      ++holes;
    }
  }
  if (holes == 0) return 0;
  for (int j = 0; j < mask.rows; ++j) {
    const int* lab = labels.ptr<int>(j);
    uchar* m = mask.ptr<uchar>(j);
    for (int i = 0; i < mask.cols; ++i)
      if (fill[lab[i]]) m[i] = 255;
  }
  return holes;
}

// Local maxima of the distance map (plateaus once, at their centroid): candidate disks.
std::vector<Disk> distancePeaks(const cv::Mat& dist, double minRadius) {
  cv::Mat dil;
  cv::dilate(dist, dil, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat isMax =
      (dist >= dil - kPlateauTolerance) & (dist > 0) & (dist + kDistanceBias >= minRadius);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(isMax, labels, stats, centroids, 8, CV_32S);
  std::vector<Disk> peaks;
  for (int l = 1; l < n; ++l) {
    const int x0 = stats.at<int>(l, cv::CC_STAT_LEFT), y0 = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    float top = 0;
    for (int j = y0; j < y0 + h; ++j)
      for (int i = x0; i < x0 + w; ++i)
        if (labels.at<int>(j, i) == l) top = std::max(top, dist.at<float>(j, i));
    double su = 0, sv = 0;
    int count = 0;
    for (int j = y0; j < y0 + h; ++j)
      for (int i = x0; i < x0 + w; ++i)
        if (labels.at<int>(j, i) == l && dist.at<float>(j, i) >= top - kPlateauTolerance) {
          su += i + 0.5;
          sv += j + 0.5;
          ++count;
        }
    Disk d;
    d.u = su / count;
    d.v = sv / count;
    d.r = top + kDistanceBias;
    d.score = d.r;
    peaks.push_back(d);
  }
  return peaks;
}

// cv::HoughCircles on the grey image (slightly blurred), radii in [rLow, rHigh] [px], the
// smallest disk expected of radius rSmall.
std::vector<Disk> houghCandidates(const cv::Mat& s, double lo, double hi, const cv::Mat& dist,
                                  double rLow, double rHigh, double rSmall) {
  cv::Mat u8, blurred;
  s.convertTo(u8, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  // More blur merges the edges of touching disks.
  cv::GaussianBlur(u8, blurred, cv::Size(0, 0), 1.0);
  const int rmin = std::max(1, static_cast<int>(std::floor(rLow)));
  const int rmax = std::max(rmin + 1, static_cast<int>(std::ceil(rHigh)));
  // Centres of touching disks are two radii apart: one smallest radius at least between
  // centres; votes: 30 % of the smallest circle's perimeter.
  const double minDist = std::max(2.0, rSmall);
  const double votes = std::max(6.0, 0.3 * 2 * M_PI * rSmall);
  std::vector<cv::Vec3f> circles;
  cv::HoughCircles(blurred, circles, cv::HOUGH_GRADIENT, 1, minDist, 100, votes, rmin, rmax);
  std::vector<Disk> out;
  for (std::size_t k = 0; k < circles.size(); ++k) {
    Disk d;
    d.u = circles[k][0] + 0.5;  // OpenCV's centres count from pixel centres
    d.v = circles[k][1] + 0.5;
    d.r = circles[k][2];
    d.score = static_cast<double>(circles.size() - k);  // as returned: most votes first
    // Kept where the centre is well inside the solid; Hough's radius can be too large for a
    // disk among others: no more than the solid around the centre allows.
    const int i = std::clamp(static_cast<int>(circles[k][0]), 0, dist.cols - 1);
    const int j = std::clamp(static_cast<int>(circles[k][1]), 0, dist.rows - 1);
    const double room = dist.at<float>(j, i) + kDistanceBias;
    if (room < 0.5 * d.r) continue;
    d.r = std::min(d.r, room + 1.0);
    out.push_back(d);
  }
  return out;
}

// The fit of each disk: RMS distance from its circle of the boundary points nearest to it
// (|distance - r| < r / 2, on the side facing out), leaving out those farther than 3 robust
// standard deviations (1.4826 x the median distance) and kResidualCutMin: the necks at the
// contacts with its neighbours and points of the neighbours themselves.
std::vector<DiskFit> fitQuality(const std::vector<Disk>& disks, const std::vector<EdgePoint>& pts,
                                double pixelSize, int width, int height) {
  double grow = 0;
  for (const auto& d : disks) grow = std::max(grow, 0.5 * d.r);
  const DiskGrid grid(disks, grow, width, height);
  std::vector<std::vector<double>> res(disks.size());  // |distance - r| of each disk's points
  std::vector<DiskFit> fits(disks.size());
  for (const auto& p : pts) {
    double residual = 0;
    const int best = nearestDisk(
        p, disks, grid, [&](int k) { return 0.5 * disks[k].r; }, residual);
    if (best >= 0) res[best].push_back(residual);
  }
  for (std::size_t k = 0; k < disks.size(); ++k)
    fits[k] = fitOfResiduals(res[k], disks[k].r, pixelSize);
  return fits;
}

// Solid pixels whose centre lies in a disk, over all solid pixels of mask.
double coverage(const std::vector<Disk>& disks, const cv::Mat& mask) {
  cv::Mat in(mask.size(), CV_8U, cv::Scalar(0));
  for (const auto& d : disks) {
    const int i0 = std::max(0, static_cast<int>(std::floor(d.u - d.r)));
    const int i1 = std::min(mask.cols - 1, static_cast<int>(std::ceil(d.u + d.r)));
    const int j0 = std::max(0, static_cast<int>(std::floor(d.v - d.r)));
    const int j1 = std::min(mask.rows - 1, static_cast<int>(std::ceil(d.v + d.r)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (std::hypot(i + 0.5 - d.u, j + 0.5 - d.v) < d.r) in.at<uchar>(j, i) = 255;
  }
  const int solid = cv::countNonZero(mask);
  return solid > 0 ? cv::countNonZero(in & mask) / static_cast<double>(solid) : 0.0;
}

std::string show(double v) { return fmt::format("{:.6g}", v); }

// Refuses bad options before the image is read.
void checkOptions(const ImagePackingOptions& o) {
  const std::string& file = o.image;
  if (!(o.pixelSize > 0) || !std::isfinite(o.pixelSize))
    refuse(file, "pixel_size",
           fmt::format("the pixel size must be > 0 [m], got {}", show(o.pixelSize)));
  if (o.threshold && !(*o.threshold >= 0 && *o.threshold <= 1))
    refuse(file, "threshold",
           fmt::format("the threshold is a grey level in [0, 1] of the full scale, got {}",
                       show(*o.threshold)));
  if (!(o.minRadius >= 0) || !std::isfinite(o.minRadius))
    refuse(file, "min_radius",
           fmt::format("the minimum radius must be >= 0 [m], got {}", show(o.minRadius)));
}

}  // namespace

DiskFit fitOfResiduals(const std::vector<double>& residuals, double radius, double unit) {
  DiskFit f;
  double cut = kResidualCutMin;
  if (!residuals.empty()) {
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    cut = std::max(cut, 3 * 1.4826 * sorted[sorted.size() / 2]);
  }
  double sum = 0;
  for (double x : residuals)
    if (x <= cut) {
      sum += x * x;
      ++f.points;
    }
  f.residualPx = f.points > 0 ? std::sqrt(sum / f.points) : 0.0;
  f.residual = f.residualPx * unit;
  f.poor = f.residualPx > kPoorFitFraction * radius && f.residualPx > kPoorFitFloor;
  return f;
}

ImagePacking packingFromImage(const ImagePackingOptions& o) {
  // A path that does not exist is the first thing to say, before the options that go with it.
  std::error_code ec;
  if (!std::filesystem::exists(o.image, ec))
    refuse(o.image, "image", "cannot be read: no such file or folder");
  checkOptions(o);
  return packingFromImageData(detail::readImageFile(o.image), o);
}

ImagePacking packingFromImageData(const std::string& bytes, const ImagePackingOptions& o) {
  checkOptions(o);
  const std::string& file = o.image;
  const cv::Mat grey = detail::decodeGrey(bytes, file);
  ImagePacking out;
  out.width = grey.cols;
  out.height = grey.rows;

  // Solid bright.
  cv::Mat s = o.solidIsDark ? cv::Mat(1.0 - grey) : grey;
  double lo = 0, hi = 0;
  cv::minMaxLoc(s, &lo, &hi);
  const bool twoLevel = cv::countNonZero((s != lo) & (s != hi)) == 0;
  double level = 0;
  if (o.threshold) {
    level = o.solidIsDark ? 1 - *o.threshold : *o.threshold;
  } else if (hi - lo <= 1e-9) {
    refuse(file, "image",
           fmt::format("empty after thresholding: the image is uniform (grey level {}), "
                       "no solid to find",
                       show(grey.at<float>(0, 0))));
  } else {
    level = detail::otsuLevel(s, lo, hi);
  }
  out.threshold = o.solidIsDark ? 1 - level : level;

  cv::Mat mask = s > level;
  const int solid = cv::countNonZero(mask);
  const double total = static_cast<double>(mask.rows) * mask.cols;
  out.solidFraction = solid / total;
  const std::string side = o.solidIsDark ? "darker" : "brighter";
  if (solid == 0)
    refuse(file, "image",
           fmt::format("empty after thresholding: no pixel is {} than the threshold {} (no solid)",
                       side, show(out.threshold)));
  if (solid == static_cast<int>(total))
    refuse(file, "image",
           fmt::format("empty after thresholding: every pixel is {} than the threshold {} "
                       "(all solid, no pore)",
                       side, show(out.threshold)));

  out.holesFilled = fillHoles(mask);
  cv::Mat clean;
  cv::morphologyEx(mask, clean, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)));
  cv::Mat dist;
  cv::distanceTransform(clean, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);

  const double minRadius = o.minRadius > 0 ? o.minRadius / o.pixelSize : 2.0;  // [px]
  std::vector<Disk> candidates;
  if (o.method == ImageMethod::Distance) {
    candidates = distancePeaks(dist, minRadius);
  } else {
    // The radius range: from the smallest disk the distance map shows (no smaller than the
    // minimum radius), less a quarter, to its largest distance value, plus a fifth.
    const std::vector<Disk> peaks =
        suppress(distancePeaks(dist, minRadius), minRadius, out.width, out.height);
    double rLow = std::numeric_limits<double>::infinity(), rHigh = 0;
    for (const auto& p : peaks) {
      rLow = std::min(rLow, p.r);
      rHigh = std::max(rHigh, p.r);
    }
    if (!peaks.empty()) {
      candidates = houghCandidates(s, lo, hi, dist, std::max(minRadius, 0.75 * rLow),
                                   1.2 * rHigh + 1, std::max(minRadius, rLow));
    }
  }
  std::vector<Disk> disks = suppress(candidates, minRadius, out.width, out.height);
  const std::vector<EdgePoint> boundary = boundaryPoints(s, mask, level, twoLevel);
  if (!disks.empty()) {
    disks = refine(disks, boundary, out.width, out.height);
    for (auto& d : disks) d.score = d.r;
    disks = suppress(disks, minRadius, out.width, out.height);
    // A disk cut by the image's edge may be fitted with its centre just outside: less than half
    // of it is in the section, and a centre outside would lie outside the domain. Dropped.
    disks.erase(
        std::remove_if(disks.begin(), disks.end(),
                       [&](const Disk& d) {
                         return !(d.u >= 0 && d.u <= out.width && d.v >= 0 && d.v <= out.height);
                       }),
        disks.end());
  }
  if (disks.empty())
    refuse(file, "image",
           fmt::format("no disks found (method \"{}\", smallest radius {} px)",
                       choiceName(o.method), show(minRadius)));

  out.particles.reserve(disks.size());
  long id = 0;
  for (const auto& d : disks) {
    Particle p;
    p.id = ++id;
    p.x = d.u * o.pixelSize;
    p.y = (out.height - d.v) * o.pixelSize;
    p.radius = d.r * o.pixelSize;
    out.particles.push_back(p);
  }

  // Quality: each disk's fit, and how much of the solid the disks account for.
  out.fits = fitQuality(disks, boundary, o.pixelSize, out.width, out.height);
  out.diskCoverage = coverage(disks, mask);
  const auto poorFits = static_cast<std::size_t>(
      std::count_if(out.fits.begin(), out.fits.end(), [](const DiskFit& f) { return f.poor; }));
  out.inverted = out.diskCoverage < kPolarityCoverage ||
                 (out.solidFraction > kPolaritySolidFraction && 2 * poorFits >= disks.size());
  if (out.inverted) {
    out.warnings.push_back(fmt::format(
        "{}: image: the polarity looks inverted: the {} disks cover {:.0f} % of the {} phase "
        "taken for solid (solid fraction {:.2f}), {} of them fit poorly; if the particles are "
        "the {} phase, {}",
        file, disks.size(), 100 * out.diskCoverage, side.substr(0, side.size() - 2),
        out.solidFraction, poorFits, o.solidIsDark ? "bright" : "dark",
        o.solidIsDark ? "leave out --solid-dark (packing.solid_is_dark = false)"
                      : "give --solid-dark (packing.solid_is_dark = true)"));
  }
  int poor = 0;
  for (std::size_t k = 0; k < disks.size(); ++k) {
    const DiskFit& f = out.fits[k];
    if (!f.poor) continue;
    if (++poor > 10) continue;
    out.warnings.push_back(fmt::format(
        "{}: image: disk {} at ({:.1f}, {:.1f}) px of radius {:.1f} px fits its boundary poorly: "
        "RMS residual {:.2f} px ({:.3g} m, {:.0f} % of the radius; above {:.0f} % and {} px is "
        "poor)",
        file, k + 1, disks[k].u, disks[k].v, disks[k].r, f.residualPx, f.residual,
        100 * f.residualPx / disks[k].r, 100 * kPoorFitFraction, kPoorFitFloor));
  }
  if (poor > 10)
    out.warnings.push_back(
        fmt::format("{}: image: {} more disks fit their boundary poorly", file, poor - 10));
  return out;
}

}  // namespace lbdem::coupling
