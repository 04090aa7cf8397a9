#include "circle_fit.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace lbdem::coupling::detail {

namespace {

// The 3x3 normal equations a x = b by LU with partial pivoting: false where a pivot is below
// 1e-300 in magnitude (a singular system) or the solution is not finite.
bool solveNormalEquations(const Eigen::Matrix3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& x) {
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(a);
  if (lu.matrixLU().diagonal().cwiseAbs().minCoeff() < 1e-300) return false;
  x = lu.solve(b);
  return x.allFinite();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Angle [rad] of the circle covered by the points: 2 pi less the largest gap between them.
double coverage(const std::vector<EdgePoint>& pts, const std::vector<int>& idx, const Circle& c) {
  if (idx.size() < 2) return 0;
  std::vector<double> ang;
  ang.reserve(idx.size());
  for (int i : idx) ang.push_back(std::atan2(pts[i].v - c.v, pts[i].u - c.u));
  std::sort(ang.begin(), ang.end());
  double gap = ang.front() + 2 * M_PI - ang.back();
  for (std::size_t k = 1; k < ang.size(); ++k) gap = std::max(gap, ang[k] - ang[k - 1]);
  return 2 * M_PI - gap;
}

}  // namespace

bool kasaFit(const std::vector<EdgePoint>& pts, const std::vector<int>& idx, Circle& c) {
  if (idx.size() < 3) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : idx) mean += Eigen::Vector2d(pts[i].u, pts[i].v);
  mean /= static_cast<double>(idx.size());
  // Normal equations of the rows (x, y, 1) s = -(x^2 + y^2), s = (D, E, F).
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i : idx) {
    const Eigen::Vector2d p = Eigen::Vector2d(pts[i].u, pts[i].v) - mean;
    const Eigen::Vector3d row(p.x(), p.y(), 1);
    a.noalias() += row * row.transpose();
    b -= p.squaredNorm() * row;
  }
  Eigen::Vector3d s;
  if (!solveNormalEquations(a, b, s)) return false;
  const double r2 = 0.25 * s.head<2>().squaredNorm() - s.z();
  if (!(r2 > 0)) return false;
  c.u = mean.x() - 0.5 * s.x();
  c.v = mean.y() - 0.5 * s.y();
  c.r = std::sqrt(r2);
  return true;
}

bool geometricFit(const std::vector<EdgePoint>& pts, const std::vector<int>& idx, Circle& c) {
  Eigen::Vector3d x(c.u, c.v, c.r);  // centre and radius
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int i : idx) {
      const double du = pts[i].u - x.x(), dv = pts[i].v - x.y();
      const double dist = std::hypot(du, dv);
      if (dist < 1e-12) continue;
      const Eigen::Vector3d j(-du / dist, -dv / dist, -1);  // d(dist - r) / d(u, v, r)
      a.noalias() += j * j.transpose();
      b -= (dist - x.z()) * j;
    }
    Eigen::Vector3d s;
    if (!solveNormalEquations(a, b, s)) return false;
    x += s;
    if (!(x.z() > 0)) return false;
    if (s.lpNorm<1>() < 1e-10) break;
  }
  c.u = x.x();
  c.v = x.y();
  c.r = x.z();
  return true;
}

FitResult robustFit(const std::vector<EdgePoint>& pts, const Circle& start) {
  FitResult out;
  out.circle = start;
  std::vector<int> idx(pts.size());
  std::iota(idx.begin(), idx.end(), 0);
  Circle c = start;
  for (int round = 0; round < 6; ++round) {
    if (idx.size() < 8) return out;
    Circle k = c;
    if (!kasaFit(pts, idx, k)) k = c;
    if (!geometricFit(pts, idx, k)) return out;
    std::vector<double> res(pts.size()), absIn;
    for (std::size_t i = 0; i < pts.size(); ++i)
      res[i] = std::hypot(pts[i].u - k.u, pts[i].v - k.v) - k.r;
    for (int i : idx) absIn.push_back(std::abs(res[i]));
    const double sigma = 1.4826 * median(absIn);
    const double cut = std::max(3 * sigma, 0.3);
    std::vector<int> next;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (std::abs(res[i]) < cut) next.push_back(static_cast<int>(i));
    c = k;
    out.sigma = sigma;
    if (next == idx) break;
    idx = std::move(next);
  }
  if (idx.size() < 8) return out;
  // Enough of the circle seen, and near where it started.
  if (coverage(pts, idx, c) < M_PI / 2) return out;
  if (std::hypot(c.u - start.u, c.v - start.v) > 0.5 * start.r + 1) return out;
  if (std::abs(c.r - start.r) > 0.5 * start.r + 1) return out;
  out.circle = c;
  out.ok = true;
  return out;
}

}  // namespace lbdem::coupling::detail
