#include "solid_field.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <utility>

#include "axis_pieces.h"
#include "sphere_overlap.h"
#include "union_overlap.h"

namespace lbdem::lbm {

namespace {

constexpr double pi = 3.14159265358979323846;

// theta - sin(theta) without cancellation: the series sum_k (-1)^(k+1) theta^(2k+1) / (2k+1)!
// below 1/2 (eight terms leave a relative error under 1e-20), the direct difference above.
double thetaMinusSin(double theta) {
  if (theta > 0.5) return theta - std::sin(theta);
  const double t2 = theta * theta;
  double term = theta * t2 / 6.0, sum = 0.0;
  for (int k = 1; k <= 8; ++k) {
    sum += term;
    term *= -t2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
  }
  return sum;
}

// Half-chord of the circle of radius r at abscissa u, sqrt(r^2 - u^2), factored as
// sqrt((r - u)(r + u)) to keep its relative accuracy near |u| = r.
double halfChord(double r, double u) { return std::sqrt(std::max(0.0, (r - u) * (r + u))); }

// Area of {a <= u <= b, q <= v <= h(u)} for 0 <= a < b <= r where h >= q on [a, b], given the
// heights ha = h(a), hb = h(b): the trapezoid under the chord from (a, ha) to (b, hb) plus the
// circular segment between chord and arc, (r^2 / 2)(theta - sin theta), theta = 2 asin(c / 2r)
// for the chord length c.
double areaUnderArc(double r, double a, double ha, double b, double hb, double q) {
  const double trapezoid = 0.5 * (b - a) * (std::max(0.0, ha - q) + std::max(0.0, hb - q));
  const double chord = std::hypot(b - a, ha - hb);
  const double theta = 2.0 * std::asin(std::min(1.0, chord / (2.0 * r)));
  return trapezoid + 0.5 * r * r * thetaMinusSin(theta);
}

// Area of the disk of radius r about the origin within [p0, p1] x [q0, q1], p0, q0 >= 0 (one
// quadrant): full height q1 - q0 for u <= s1 = sqrt(r^2 - q1^2), the area under the arc down to
// q0 for s1 < u < s0 = sqrt(r^2 - q0^2), nothing beyond s0. Where the arc part starts at s1 or
// ends at s0 its height is q1 or q0 exactly: recomputing h(s0) = sqrt((r - s0)(r + s0)) would
// lose digits to r - s0 when q0 << r.
double quadrantArea(double r, double p0, double p1, double q0, double q1) {
  p1 = std::min(p1, r);
  q1 = std::min(q1, r);
  if (p0 >= p1 || q0 >= q1) return 0.0;
  const double s1 = halfChord(r, q1), s0 = halfChord(r, q0);
  const double full = (q1 - q0) * std::max(0.0, std::min(p1, s1) - p0);
  const bool cutLeft = p0 > s1, cutRight = p1 < s0;
  const double a = cutLeft ? p0 : s1, b = cutRight ? p1 : s0;
  if (!(b > a)) return full;
  const double ha = cutLeft ? halfChord(r, p0) : q1, hb = cutRight ? halfChord(r, p1) : q0;
  return full + areaUnderArc(r, a, ha, b, hb, q0);
}

// Centre coordinate wrapped into [0, n) on a periodic axis, c - n floor(c / n) (kept as is on
// a non-periodic one), so that the image range below stays short.
double wrap(bool periodic, int n, double c) {
  return periodic && n > 0 ? c - n * std::floor(c / n) : c;
}

// Range [first, last] of periodic image shifts k for which the extent [c - r + k n, c + r + k n]
// of the wrapped centre c can reach the cells [lo, hi) ({0, 0} on a non-periodic axis).
std::pair<int, int> imageRange(bool periodic, int n, double c, double r, int lo, int hi) {
  if (!periodic || n <= 0) return {0, 0};
  // r may exceed the period; the cap (absurd sizes only) keeps the casts defined.
  const double reach = std::min(std::ceil(r / n) + 1.0, 1024.0);
  return {int(std::max(std::floor((lo - (c + r)) / n), -reach)),
          int(std::min(std::ceil((hi - (c - r)) / n), reach))};
}

}  // namespace

// Exact overlap: shift to the centre, split the rectangle at the centre's axes, reflect each
// piece into the first quadrant and add the quadrant areas (with exact shortcuts for a disk
// inside the rectangle, pi r^2, and a rectangle inside the disk, its own area).
double diskRectangleOverlap(double cx, double cy, double r, double x0, double y0, double x1,
                            double y1) {
  if (!(r > 0.0) || !(x1 > x0) || !(y1 > y0)) return 0.0;
  const double u0 = x0 - cx, u1 = x1 - cx, v0 = y0 - cy, v1 = y1 - cy;
  if (u0 >= r || u1 <= -r || v0 >= r || v1 <= -r) return 0.0;
  if (u0 <= -r && u1 >= r && v0 <= -r && v1 >= r) return pi * r * r;
  const double rectangle = (x1 - x0) * (y1 - y0);
  const double fu = std::max(-u0, u1), fv = std::max(-v0, v1);
  if (fu * fu + fv * fv <= r * r) return rectangle;

  // Each axis' pieces on either side of the centre, reflected to non-negative coordinates.
  const detail::AxisPieces pu = detail::splitAtCentre(u0, u1), pv = detail::splitAtCentre(v0, v1);
  double area = 0.0;
  for (int i = 0; i < pu.count; ++i) {
    for (int j = 0; j < pv.count; ++j) {
      area += quadrantArea(r, pu.piece[i][0], pu.piece[i][1], pv.piece[j][0], pv.piece[j][1]);
    }
  }
  return std::min(area, rectangle);
}

// The lattice must hold this rank's block.
void SolidField::checkBlock(int nx, int ny, int nz) {
  const Box& box = decomposition_.local();
  if (nx != box.nx || ny != box.ny || nz != box.nz) {
    throw std::invalid_argument("SolidField: the lattice does not match the rank's block");
  }
}

// The cells of one particle (and of its periodic images) in this block, with their fractions:
// a disk's exact area (2D) or a sphere's exact volume (3D) in each cell of each image's bounding
// box, or 1 minus it over the whole block for a container (the solid outside it); a cylinder's
// is 1 minus the circle's exact area in the cell's square, the same in every layer.
void SolidField::computeFootprint(int disk, const Disk& d) {
  const Box& box = decomposition_.local();
  const bool threeD = threeD_();
  const int dims = threeD ? 3 : 2;
  Footprint& out = footprints_[std::size_t(disk)];
  out.runs.clear();
  out.eps.clear();
  if (d.container == Container::Fixed) {
    out = fixed_;
    return;
  }
  const double centre[3] = {d.x, d.y, threeD ? d.z : 0.0};
  if (!(d.r > 0.0) || !std::isfinite(d.r) || !std::isfinite(centre[0]) ||
      !std::isfinite(centre[1]) || !std::isfinite(centre[2]))
    return;
  // A cylinder's fractions in one layer of the block (x fastest), which every layer repeats.
  const bool cylinder = threeD && d.container == Container::Cylinder;
  const std::size_t width = std::size_t(box.nx);
  std::vector<double> section;
  if (cylinder) {
    section.resize(width * std::size_t(box.ny));
    for (int y = 0; y < box.ny; ++y) {
      for (int x = 0; x < box.nx; ++x) {
        const double gx = box.x0 + x, gy = box.y0 + y;
        section[std::size_t(x) + std::size_t(y) * width] =
            1.0 - diskRectangleOverlap(d.x, d.y, d.r, gx, gy, gx + 1.0, gy + 1.0);
      }
    }
  }
  // Cells [lo, hi) (global indices; z is [0, 1) in 2D) against the particle centred at p.
  auto add = [&](const double(&p)[3], const int(&lo)[3], const int(&hi)[3]) {
    for (int gz = lo[2]; gz < hi[2]; ++gz) {
      for (int gy = lo[1]; gy < hi[1]; ++gy) {
        const int row = (gy - box.y0) + box.ny * (gz - box.z0);
        for (int gx = lo[0]; gx < hi[0]; ++gx) {
          double eps;
          if (cylinder) {
            eps = section[std::size_t(gx - box.x0) + std::size_t(gy - box.y0) * width];
          } else {
            eps = threeD ? sphereBoxOverlap(p[0], p[1], p[2], d.r, gx, gy, gz, gx + 1.0, gy + 1.0,
                                            gz + 1.0)
                         : diskRectangleOverlap(p[0], p[1], d.r, gx, gy, gx + 1.0, gy + 1.0);
            if (d.container != Container::None) eps = 1.0 - eps;  // a 2D cylinder is a circle
          }
          if (!(eps > 1e-14)) continue;
          const int x = gx - box.x0;
          if (out.runs.empty() || out.runs.back().row != row ||
              out.runs.back().x0 + out.runs.back().n != x) {
            out.runs.push_back({row, x, 0, int(out.eps.size())});
          }
          ++out.runs.back().n;
          out.eps.push_back(eps);
        }
      }
    }
  };
  int lo[3] = {box.x0, box.y0, box.z0}, hi[3] = {box.x0 + box.nx, box.y0 + box.ny, box.z0 + box.nz};
  if (d.container != Container::None) {
    add(centre, lo, hi);
    return;
  }
  double c[3] = {0.0, 0.0, 0.0};
  std::pair<int, int> images[3] = {{0, 0}, {0, 0}, {0, 0}};
  for (int a = 0; a < dims; ++a) {
    const int n = decomposition_.globalSize(a);
    c[a] = wrap(periodic_(a), n, centre[a]);
    images[a] = imageRange(periodic_(a), n, c[a], d.r, box.start(a), box.start(a) + box.size(a));
  }
  for (int kz = images[2].first; kz <= images[2].second; ++kz) {
    for (int ky = images[1].first; ky <= images[1].second; ++ky) {
      for (int kx = images[0].first; kx <= images[0].second; ++kx) {
        const int k[3] = {kx, ky, kz};
        double p[3] = {0.0, 0.0, 0.0};
        bool empty = false;
        for (int a = 0; a < dims; ++a) {
          p[a] = c[a] + double(k[a]) * period_(a);
          lo[a] = int(std::max(std::floor(p[a] - d.r), double(box.start(a))));
          hi[a] = int(std::min(std::ceil(p[a] + d.r), double(box.start(a) + box.size(a))));
          empty = empty || lo[a] >= hi[a];
        }
        if (!empty) add(p, lo, hi);
      }
    }
  }
}

// Runs of the covered cells of each row, as computeFootprint lays a container's out.
void SolidField::setFixedSolid(const std::vector<float>& eps) {
  const Box& box = decomposition_.local();
  const std::size_t nx = std::size_t(box.nx), rows = std::size_t(box.ny) * std::size_t(box.nz);
  if (eps.size() != nx * rows)
    throw std::invalid_argument("SolidField::setFixedSolid: the field does not match the block");
  Footprint out;
  for (std::size_t row = 0; row < rows; ++row) {
    const float* line = eps.data() + row * nx;
    for (std::size_t x = 0; x < nx; ++x) {
      const double e = line[x];
      if (!(e >= 0.0 && e <= 1.0))
        throw std::invalid_argument("SolidField::setFixedSolid: a fraction outside [0, 1]");
      if (!(e > 1e-14)) continue;
      if (out.runs.empty() || out.runs.back().row != int(row) ||
          out.runs.back().x0 + out.runs.back().n != int(x))
        out.runs.push_back({int(row), int(x), 0, int(out.eps.size())});
      ++out.runs.back().n;
      out.eps.push_back(e);
    }
  }
  fixed_ = std::move(out);
}

// Recomputes the footprints of the disks that moved by more than the tolerance (all of them
// when the set of disks changed), lays the cells out again if any did, and sets every entry's
// solid velocity from the disks' current motion.
void SolidField::build(const std::vector<Disk>& disks, double tolerance) {
  const bool sameSet = disks.size() == mapped_.size();
  bool changed = !sameSet || version_ == 0;
  footprints_.resize(disks.size());
  mapped_.resize(disks.size());
  moved_.clear();
  for (std::size_t i = 0; i < disks.size(); ++i) {
    const Disk& d = disks[i];
    const Disk& m = mapped_[i];
    const bool moved = !sameSet || d.container != m.container || d.r != m.r || d.body != m.body ||
                       !(std::abs(d.x - m.x) <= tolerance) || !(std::abs(d.y - m.y) <= tolerance) ||
                       !(std::abs(d.z - m.z) <= tolerance);
    if (moved) moved_.push_back(int(i));
  }
  mapMoved(disks);
  changed = changed || !moved_.empty();
  disks_.assign(disks.begin(), disks.end());
  if (changed) {
    layOutCells();
    ++version_;
  }
  setSolidVelocities();
}

// The footprints of the disks in moved_ at their positions in `at`, which mapped_ then records.
// Each footprint is its own disk's, so the threads share the disks; an exception (an allocation
// that failed) is passed on once the loop is done.
void SolidField::mapMoved(const std::vector<Disk>& at) {
  const int count = int(moved_.size());
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic) if (count > 1)
  for (int k = 0; k < count; ++k) {
    const std::size_t i = std::size_t(moved_[std::size_t(k)]);
    try {
      computeFootprint(int(i), at[i]);
    } catch (...) {
#pragma omp critical(lbdem_solid_field_failure)
      failure = std::current_exception();
    }
    mapped_[i] = at[i];
  }
  if (failure) std::rethrow_exception(failure);
}

void SolidField::restore(const std::vector<Disk>& mapped, const std::vector<Disk>& disks) {
  if (mapped.size() != disks.size())
    throw std::invalid_argument("SolidField::restore: mapped and disks differ in number");
  footprints_.resize(disks.size());
  mapped_.resize(disks.size());
  moved_.resize(disks.size());
  for (std::size_t i = 0; i < moved_.size(); ++i) moved_[i] = int(i);
  mapMoved(mapped);
  disks_ = disks;
  layOutCells();
  ++version_;
  setSolidVelocities();
}

// Groups the footprints by node, in memory order: the runs are sorted into rows by a counting
// sort (stable: disk order within a row); then, the rows shared among the threads, each row's
// runs are put in increasing x and its cells and entries counted, the counts summed into each
// row's place in the arrays, and the rows laid out there (layOutRow). Every step touches the
// covered cells only, in order. Last, each cell's total is capped at 1 by scaling its entries
// by 1 / sum.
void SolidField::layOutCells() {
  const Box& box = decomposition_.local();
  const int rows = box.ny * box.nz;
  rowStart_.assign(std::size_t(rows) + 1, 0);
  for (const Footprint& footprint : footprints_) {
    for (const Run& run : footprint.runs) ++rowStart_[std::size_t(run.row) + 1];
  }
  for (int r = 0; r < rows; ++r) rowStart_[std::size_t(r) + 1] += rowStart_[std::size_t(r)];
  byRow_.resize(std::size_t(rowStart_[std::size_t(rows)]));
  for (int disk = 0; disk < int(footprints_.size()); ++disk) {
    const std::vector<Run>& runs = footprints_[std::size_t(disk)].runs;
    for (int k = 0; k < int(runs.size()); ++k) {
      // rowStart_[row] counts up to the row's end; it is set back below.
      byRow_[std::size_t(rowStart_[std::size_t(runs[std::size_t(k)].row)]++)] = {disk, k};
    }
  }
  for (int r = rows; r > 0; --r) rowStart_[std::size_t(r)] = rowStart_[std::size_t(r) - 1];
  rowStart_[0] = 0;

  // Per row: its runs by x, and how many cells and entries it has (a union of intervals).
  rowCells_.assign(std::size_t(rows) + 1, 0);
  rowEntries_.assign(std::size_t(rows) + 1, 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (int r = 0; r < rows; ++r) {
    RunRef* refs = byRow_.data() + rowStart_[std::size_t(r)];
    const int count = rowStart_[std::size_t(r) + 1] - rowStart_[std::size_t(r)];
    for (int i = 1; i < count; ++i) {  // insertion sort by x0: a row has few runs
      const RunRef key = refs[i];
      int j = i;
      for (; j > 0 && run(refs[j - 1]).x0 > run(key).x0; --j) refs[j] = refs[j - 1];
      refs[j] = key;
    }
    int cells = 0, entries = 0, end = 0;
    for (int i = 0; i < count; ++i) {
      const Run& q = run(refs[i]);
      entries += q.n;
      cells += std::max(0, q.x0 + q.n - std::max(q.x0, end));
      end = std::max(end, q.x0 + q.n);
    }
    rowCells_[std::size_t(r) + 1] = cells;
    rowEntries_[std::size_t(r) + 1] = entries;
  }
  int widest = 0;  // most runs in a row
  for (int r = 0; r < rows; ++r) {
    rowCells_[std::size_t(r) + 1] += rowCells_[std::size_t(r)];
    rowEntries_[std::size_t(r) + 1] += rowEntries_[std::size_t(r)];
    widest = std::max(widest, rowStart_[std::size_t(r) + 1] - rowStart_[std::size_t(r)]);
  }
  // The arrays keep their capacity between layouts; resize() initialises only what it adds.
  cells_.resize(std::size_t(rowCells_[std::size_t(rows)]));
  entries_.resize(std::size_t(rowEntries_[std::size_t(rows)]));
#if defined(_OPENMP)
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  scratchRuns_.resize(std::size_t(threads) * std::size_t(widest));
  scratchX_.resize(std::size_t(threads) * std::size_t(box.nx));
#pragma omp parallel
  {
#if defined(_OPENMP)
    const std::size_t t = std::size_t(omp_get_thread_num());
#else
    const std::size_t t = 0;
#endif
    RowScratch scratch{scratchRuns_.data() + t * std::size_t(widest),
                       scratchX_.data() + t * std::size_t(box.nx)};
#pragma omp for schedule(dynamic, 64)
    for (int r = 0; r < rows; ++r) {
      if (rowStart_[std::size_t(r) + 1] > rowStart_[std::size_t(r)]) {
        layOutRow(r, r % box.ny, r / box.ny, scratch);
      }
    }
  }
  mergeBodies();
  // Totals; an over-full cell is scaled to exactly 1, the last entry taking the remainder so
  // that its entries, added in order, give exactly 1.
  const std::ptrdiff_t n = std::ptrdiff_t(cells_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < n; ++c) {
    Cell& cell = cells_[std::size_t(c)];
    Entry* e = entries_.data() + cell.first;
    double sum = 0.0;
    for (int k = 0; k < cell.count; ++k) sum += e[k].eps;
    if (sum > 1.0) {
      double partial = 0.0;
      for (int k = 0; k + 1 < cell.count; ++k) {
        e[k].eps /= sum;
        partial += e[k].eps;
      }
      e[cell.count - 1].eps = std::max(0.0, 1.0 - partial);
      sum = 1.0;
    }
    cell.eps = sum;
  }
}

// Where two or more spheres (disks) of one body cover a cell, their entries become one, the
// first's, of the fraction their union covers there (unionBoxOverlap, each sphere at its
// image nearest the cell, as mapped). Entries keep their order; nothing is done without bodies.
void SolidField::mergeBodies() {
  if (std::none_of(mapped_.begin(), mapped_.end(), [](const Disk& d) { return d.body >= 0; }))
    return;
  const Box& box = decomposition_.local();
  const int dims = threeD_() ? 3 : 2;
  std::vector<Entry> merged;
  merged.reserve(entries_.size());
  constexpr int kMaxParts = 64;
  Ball balls[kMaxParts];
  for (Cell& cell : cells_) {
    const Entry* e = entries_.data() + cell.first;
    const int first = int(merged.size());
    for (int k = 0; k < cell.count; ++k) {
      const int body = mapped_[std::size_t(e[k].disk)].body;
      if (body < 0 || cell.count == 1) {
        merged.push_back(e[k]);
        continue;
      }
      bool seen = false;
      for (int j = 0; j < k && !seen; ++j) seen = mapped_[std::size_t(e[j].disk)].body == body;
      if (seen) continue;
      int parts = 0;
      for (int j = k; j < cell.count && parts < kMaxParts; ++j) {
        const Disk& d = mapped_[std::size_t(e[j].disk)];
        if (d.body != body) continue;
        const std::array<double, 3> arm = leverArm(d, cell.x, cell.y, cell.z);
        balls[parts++] = {box.x0 + cell.x + 0.5 - arm[0], box.y0 + cell.y + 0.5 - arm[1],
                          threeD_() ? box.z0 + cell.z + 0.5 - arm[2] : 0.0, d.r};
      }
      Entry out = e[k];
      if (parts > 1) {
        const double gx = box.x0 + cell.x, gy = box.y0 + cell.y,
                     gz = threeD_() ? box.z0 + cell.z : 0.0;
        out.eps = unionBoxOverlap(balls, parts, dims, gx, gy, gz, gx + 1.0, gy + 1.0, gz + 1.0);
      }
      merged.push_back(out);
    }
    cell.first = first;
    cell.count = int(merged.size()) - first;
  }
  entries_.swap(merged);
}

// The cells of one row, at its place in cells_ and entries_, from the runs that cross it
// (byRow_, sorted by x). Where the runs are disjoint (the rule: particles rarely overlap) each
// run's cells follow in increasing x, one entry each; where some overlap, the row's entries are
// counted per x and placed in disk order (the order of the runs before the sort).
void SolidField::layOutRow(int row, int y, int z, const RowScratch& scratch) {
  const RunRef* refs = byRow_.data() + rowStart_[std::size_t(row)];
  const int count = rowStart_[std::size_t(row) + 1] - rowStart_[std::size_t(row)];
  Cell* cell = cells_.data() + rowCells_[std::size_t(row)];
  Entry* entry = entries_.data() + rowEntries_[std::size_t(row)];
  const int rowEntries = rowEntries_[std::size_t(row) + 1] - rowEntries_[std::size_t(row)];
  if (rowCells_[std::size_t(row) + 1] - rowCells_[std::size_t(row)] == rowEntries) {
    int first = rowEntries_[std::size_t(row)];
    for (int k = 0; k < count; ++k) {
      const Run& r = run(refs[k]);
      const double* eps = footprints_[std::size_t(refs[k].disk)].eps.data() + r.first;
      const std::ptrdiff_t start = index(r.x0, y, z);
      for (int i = 0; i < r.n; ++i) {
        cell[i] = {start + i, r.x0 + i, y, 0.0, first + i, 1, z};
        entry[i] = {refs[k].disk, eps[i], 0.0, 0.0, 0.0};
      }
      cell += r.n;
      entry += r.n;
      first += r.n;
    }
    return;
  }
  // Overlapping runs: back in disk order, then a counting sort of the entries by x.
  RunRef* order = scratch.runs;
  std::copy(refs, refs + count, order);
  std::sort(order, order + count, [](const RunRef& a, const RunRef& b) {
    return a.disk != b.disk ? a.disk < b.disk : a.run < b.run;
  });
  const int x0 = run(refs[0]).x0;
  int x1 = x0;
  for (int k = 0; k < count; ++k) x1 = std::max(x1, run(refs[k]).x0 + run(refs[k]).n);
  int* perX = scratch.x;
  std::fill(perX, perX + (x1 - x0), 0);
  for (int k = 0; k < count; ++k) {
    const Run& r = run(order[k]);
    for (int i = 0; i < r.n; ++i) ++perX[r.x0 + i - x0];
  }
  int first = rowEntries_[std::size_t(row)];
  for (int x = x0; x < x1; ++x) {
    int& n = perX[x - x0];
    if (n == 0) continue;
    *cell++ = {index(x, y, z), x, y, 0.0, first, n, z};
    first += n;
    n = first - n;  // from here on: where the next entry of x goes
  }
  for (int k = 0; k < count; ++k) {
    const Run& r = run(order[k]);
    const double* eps = footprints_[std::size_t(order[k].disk)].eps.data() + r.first;
    for (int i = 0; i < r.n; ++i) {
      entries_[std::size_t(perX[r.x0 + i - x0]++)] = {order[k].disk, eps[i], 0.0, 0.0, 0.0};
    }
  }
}

// u = V + omega x (x_c - X) at each cell centre (leverArm); in 2D omega is along z.
void SolidField::setSolidVelocities() {
  const bool threeD = threeD_();
  const std::ptrdiff_t n = std::ptrdiff_t(cells_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const Cell& cell = cells_[std::size_t(i)];
    for (int k = cell.first; k < cell.first + cell.count; ++k) {
      Entry& e = entries_[std::size_t(k)];
      const Disk& d = disks_[std::size_t(e.disk)];
      const auto r = leverArm(d, cell.x, cell.y, cell.z);
      if (threeD) {
        e.ux = d.vx + (d.omegaY * r[2] - d.omega * r[1]);
        e.uy = d.vy + (d.omega * r[0] - d.omegaX * r[2]);
        e.uz = d.vz + (d.omegaX * r[1] - d.omegaY * r[0]);
      } else {
        e.ux = d.vx - d.omega * r[1];
        e.uy = d.vy + d.omega * r[0];
      }
    }
  }
}

// Total fraction of local node (x, y, z): its cell's eps (the cells are sorted by memory
// index), 0 where none (or outside the block).
double SolidField::fraction(int x, int y, int z) const {
  const Box& box = decomposition_.local();
  if (x < 0 || y < 0 || z < 0 || x >= box.nx || y >= box.ny || z >= box.nz) return 0.0;
  const std::ptrdiff_t node = index(x, y, z);
  const auto c =
      std::lower_bound(cells_.begin(), cells_.end(), node,
                       [](const Cell& cell, std::ptrdiff_t i) { return cell.index < i; });
  return c != cells_.end() && c->index == node ? c->eps : 0.0;
}

std::size_t SolidField::bytes() const {
  std::size_t n = cells_.capacity() * sizeof(Cell) + entries_.capacity() * sizeof(Entry) +
                  (rowStart_.capacity() + rowCells_.capacity() + rowEntries_.capacity() +
                   scratchX_.capacity()) *
                      sizeof(int) +
                  (byRow_.capacity() + scratchRuns_.capacity()) * sizeof(RunRef) +
                  footprints_.capacity() * sizeof(Footprint);
  for (const Footprint& f : footprints_) {
    n += f.runs.capacity() * sizeof(Run) + f.eps.capacity() * sizeof(double);
  }
  return n + fixed_.runs.capacity() * sizeof(Run) + fixed_.eps.capacity() * sizeof(double);
}

// The block's total fractions, x + nx (y + ny z), zero where no particle covers a node.
std::vector<double> SolidField::fractionField() const {
  const Box& box = decomposition_.local();
  std::vector<double> field(std::size_t(box.cells()), 0.0);
  fractions(Box{0, 0, box.nx, box.ny, 0, box.nz}, field.data());
  return field;
}

std::pair<std::vector<SolidField::Cell>::const_iterator,
          std::vector<SolidField::Cell>::const_iterator>
SolidField::layerCells(int first, int count) const {
  const bool d3 = threeD_();
  const auto layer = [d3](const Cell& c) { return d3 ? c.z : c.y; };
  const auto begin = std::partition_point(cells_.begin(), cells_.end(),
                                          [&](const Cell& c) { return layer(c) < first; });
  const auto end = std::partition_point(begin, cells_.end(),
                                        [&](const Cell& c) { return layer(c) < first + count; });
  return {begin, end};
}

void SolidField::fractions(const Box& part, double* out) const {
  const std::size_t nx = std::size_t(part.nx), ny = std::size_t(part.ny);
  std::fill(out, out + std::size_t(part.cells()), 0.0);
  const auto [begin, end] = threeD_() ? layerCells(part.z0, part.nz) : layerCells(part.y0, part.ny);
  for (auto c = begin; c != end; ++c) {
    const int x = c->x - part.x0, y = c->y - part.y0, z = c->z - part.z0;
    if (x < 0 || x >= part.nx || y < 0 || y >= part.ny || z < 0 || z >= part.nz) continue;
    out[std::size_t(x) + nx * (std::size_t(y) + ny * std::size_t(z))] = c->eps;
  }
}

}  // namespace lbdem::lbm
