// SolidField, the solid fractions of the cells covered by disks: per-cell fractions, periodic
// images, clipping, capping of over-full cells, solid velocities, ordering and rebuilds, on one
// rank and (test_solid_field_mpi) split over two. The overlap it is built from:
// test_disk_overlap.cpp.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "measured_note.h"
#include "solid_field.h"

using namespace lbdem::lbm;

using lbdem::test::note;
using lbdem::test::pi;

// ------------------------------------------------------------------------------------------
// SolidField on one rank
// ------------------------------------------------------------------------------------------

namespace {

constexpr int NX = 40, NY = 30;

// A single-rank field over the 40 x 30 lattice.
struct SerialField {
  Decomposition decomposition;
  Lattice lattice;
  SolidField field;
  SerialField(std::array<bool, 2> periodic)
      : decomposition(MPI_COMM_SELF, NX, NY, periodic, {1, 1}),
        lattice(NX, NY),
        field(decomposition, lattice) {}
};

double totalFraction(const SolidField& f) {
  double sum = 0;
  for (const auto& c : f.cells()) sum += c.eps;
  return sum;
}

// A disk's share of one cell by brute force over the whole lattice: every image k in
// {-1, 0, 1} along the periodic axes, velocity V + omega x (x_c - X_image).
struct Expected {
  int disk;
  double eps, ux, uy;
};
std::vector<std::vector<Expected>> bruteForce(const std::vector<Disk>& disks,
                                              std::array<bool, 2> periodic) {
  std::vector<std::vector<Expected>> out(std::size_t(NX) * NY);
  for (int i = 0; i < int(disks.size()); ++i) {
    const Disk& d = disks[i];
    for (int ky = periodic[1] ? -1 : 0; ky <= (periodic[1] ? 1 : 0); ++ky) {
      for (int kx = periodic[0] ? -1 : 0; kx <= (periodic[0] ? 1 : 0); ++kx) {
        const double X = d.x + kx * NX, Y = d.y + ky * NY;
        for (int gy = 0; gy < NY; ++gy) {
          for (int gx = 0; gx < NX; ++gx) {
            const double eps = diskRectangleOverlap(X, Y, d.r, gx, gy, gx + 1, gy + 1);
            if (eps <= 1e-14) continue;
            out[gx + NX * gy].push_back(
                {i, eps, d.vx - d.omega * (gy + 0.5 - Y), d.vy + d.omega * (gx + 0.5 - X)});
          }
        }
      }
    }
  }
  return out;
}

// Checks the field's cells against the brute force: same covered cells, in increasing memory
// index, contiguous entries in disk order with the right disk, fraction and velocity (1e-15:
// the same arithmetic; the cap of over-full cells to 1 redone here).
void checkAgainstBruteForce(const SolidField& f, const Lattice& lattice,
                            const std::vector<Disk>& disks, std::array<bool, 2> periodic) {
  const auto expected = bruteForce(disks, periodic);
  std::size_t covered = 0;
  for (const auto& e : expected) covered += !e.empty();
  ASSERT_EQ(f.cells().size(), covered);
  int next = 0;
  std::ptrdiff_t previous = -1;
  for (const auto& c : f.cells()) {
    EXPECT_GT(c.index, previous);
    previous = c.index;
    EXPECT_EQ(c.index, lattice.index(c.x, c.y));
    EXPECT_EQ(c.first, next);
    next += c.count;
    const auto& want = expected[c.x + NX * c.y];
    ASSERT_EQ(c.count, int(want.size())) << "cell " << c.x << ", " << c.y;
    double raw = 0;
    for (const auto& w : want) raw += w.eps;
    const double scale = raw > 1 ? 1 / raw : 1;
    double sum = 0;
    for (int k = 0; k < c.count; ++k) {
      const auto& e = f.entries()[c.first + k];
      EXPECT_EQ(e.disk, want[k].disk);
      EXPECT_NEAR(e.eps, want[k].eps * scale, 1e-15);
      EXPECT_NEAR(e.ux, want[k].ux, 1e-15);
      EXPECT_NEAR(e.uy, want[k].uy, 1e-15);
      if (k > 0) {
        EXPECT_GE(e.disk, f.entries()[c.first + k - 1].disk);
      }
      sum += e.eps;
    }
    EXPECT_EQ(c.eps, sum) << "cell total is not the sum of its entries";
    EXPECT_LE(c.eps, 1.0);
    EXPECT_EQ(f.fraction(c.x, c.y), c.eps);
  }
  EXPECT_EQ(next, int(f.entries().size()));
}

}  // namespace

TEST(SolidField, DiskInsideTheDomainSumsToItsArea) {
  SerialField s({false, false});
  EXPECT_EQ(s.field.fraction(20, 14), 0.0);  // nothing before the first build
  EXPECT_TRUE(s.field.cells().empty());
  const Disk d{20.3, 14.6, 6.2};
  s.field.build({d});
  const double full = pi * d.r * d.r;
  EXPECT_NEAR(totalFraction(s.field), full, 1e-12 * full);
  note("SolidField disk inside, relative error of the sum",
       std::abs(totalFraction(s.field) - full) / full);
  // Cells fully inside are exactly 1; the field agrees with fraction().
  EXPECT_EQ(s.field.fraction(20, 14), 1.0);
  const auto field = s.field.fractionField();
  ASSERT_EQ(field.size(), std::size_t(NX * NY));
  double sum = 0;
  for (int y = 0; y < NY; ++y) {
    for (int x = 0; x < NX; ++x) {
      EXPECT_EQ(field[x + NX * y], s.field.fraction(x, y));
      sum += field[x + NX * y];
    }
  }
  EXPECT_NEAR(sum, full, 1e-12 * full);
  checkAgainstBruteForce(s.field, s.lattice, {d}, {false, false});
}

TEST(SolidField, DiskAcrossAPeriodicBoundaryCoversBothSides) {
  {  // periodic x: the disk at x = 1.2 also covers x = 36..39 through its image at 41.2
    SerialField s({true, false});
    const Disk d{1.2, 15.3, 4.5, 0.01, -0.02, 0.003};
    s.field.build({d});
    const double full = pi * d.r * d.r;
    EXPECT_NEAR(totalFraction(s.field), full, 1e-12 * full);
    EXPECT_GT(s.field.fraction(0, 15), 0.0);
    EXPECT_GT(s.field.fraction(39, 15), 0.0);
    EXPECT_GT(s.field.fraction(37, 15), 0.0);
    checkAgainstBruteForce(s.field, s.lattice, {d}, {true, false});
  }
  {  // both periodic: a disk on the corner covers all four corners (diagonal images)
    SerialField s({true, true});
    const Disk d{39.6, 0.3, 3.7, 0.0, 0.0, -0.01};
    s.field.build({d});
    const double full = pi * d.r * d.r;
    EXPECT_NEAR(totalFraction(s.field), full, 1e-12 * full);
    EXPECT_GT(s.field.fraction(0, 0), 0.0);
    EXPECT_GT(s.field.fraction(39, 0), 0.0);
    EXPECT_GT(s.field.fraction(0, 29), 0.0);
    EXPECT_GT(s.field.fraction(39, 29), 0.0);
    checkAgainstBruteForce(s.field, s.lattice, {d}, {true, true});
  }
  {  // a centre given outside the domain is the same disk
    SerialField a({true, true}), b({true, true});
    a.field.build({{39.6, 0.3, 3.7}});
    b.field.build({{-0.4, 30.3, 3.7}});
    EXPECT_NEAR(totalFraction(b.field), totalFraction(a.field), 1e-12);
    for (int y = 0; y < NY; ++y) {
      for (int x = 0; x < NX; ++x)
        EXPECT_NEAR(a.field.fraction(x, y), b.field.fraction(x, y), 1e-13);
    }
  }
}

TEST(SolidField, NonPeriodicBoundaryClipsTheDisk) {
  SerialField s({false, false});
  const Disk d{1.2, 15.3, 4.5};
  s.field.build({d});
  const double inDomain = diskRectangleOverlap(d.x, d.y, d.r, 0, 0, NX, NY);
  EXPECT_LT(totalFraction(s.field), pi * d.r * d.r - 1.0);
  EXPECT_NEAR(totalFraction(s.field), inDomain, 1e-12 * inDomain);
  for (const auto& c : s.field.cells()) EXPECT_LT(c.x, 10);
  EXPECT_EQ(s.field.fraction(39, 15), 0.0);
  checkAgainstBruteForce(s.field, s.lattice, {d}, {false, false});
  // A disk wholly outside the domain, and a degenerate one, give nothing.
  s.field.build({{-10.0, 15.0, 3.0}, {20.0, 15.0, 0.0}, {20.0, 15.0, -1.0}});
  EXPECT_TRUE(s.field.cells().empty());
  EXPECT_TRUE(s.field.entries().empty());
}

TEST(SolidField, OverlappingDisksNeverExceedOne) {
  SerialField s({false, false});
  const std::vector<Disk> disks = {{15.0, 15.0, 5.0}, {16.5, 15.5, 5.0}};
  s.field.build(disks);
  int overfull = 0;
  for (const auto& c : s.field.cells()) {
    EXPECT_LE(c.eps, 1.0);
    double raw = 0, sum = 0;
    for (int k = 0; k < c.count; ++k) {
      const auto& e = s.field.entries()[c.first + k];
      const Disk& d = disks[e.disk];
      raw += diskRectangleOverlap(d.x, d.y, d.r, c.x, c.y, c.x + 1, c.y + 1);
      sum += e.eps;
    }
    if (raw > 1) {
      ++overfull;
      EXPECT_EQ(c.eps, 1.0);
      EXPECT_EQ(sum, 1.0) << "entries of a full shared cell must add to exactly 1";
      for (int k = 0; k < c.count; ++k) {  // shares in proportion to the raw overlaps
        const auto& e = s.field.entries()[c.first + k];
        const Disk& d = disks[e.disk];
        EXPECT_NEAR(e.eps, diskRectangleOverlap(d.x, d.y, d.r, c.x, c.y, c.x + 1, c.y + 1) / raw,
                    1e-15);
      }
    }
  }
  EXPECT_GT(overfull, 20);
  // Cell [15, 16] x [15, 16] lies inside both disks: two entries of exactly 1/2.
  const auto it = std::find_if(s.field.cells().begin(), s.field.cells().end(),
                               [](const SolidField::Cell& c) { return c.x == 15 && c.y == 15; });
  ASSERT_NE(it, s.field.cells().end());
  ASSERT_EQ(it->count, 2);
  EXPECT_EQ(s.field.entries()[it->first].disk, 0);
  EXPECT_EQ(s.field.entries()[it->first + 1].disk, 1);
  EXPECT_EQ(s.field.entries()[it->first].eps, 0.5);
  EXPECT_EQ(s.field.entries()[it->first + 1].eps, 0.5);
  EXPECT_EQ(it->eps, 1.0);
  checkAgainstBruteForce(s.field, s.lattice, disks, {false, false});
}

TEST(SolidField, SolidVelocityOfARotatingTranslatingDisk) {
  // u = V + omega e_z x (x_c - X) = (vx - omega (y_c - Y), vy + omega (x_c - X)).
  SerialField s({false, false});
  const Disk d{20.3, 14.6, 6.2, 0.013, -0.021, 0.0037};
  s.field.build({d});
  ASSERT_FALSE(s.field.cells().empty());
  for (const auto& c : s.field.cells()) {
    const auto& e = s.field.entries()[c.first];
    const double xc = c.x + 0.5, yc = c.y + 0.5;
    EXPECT_NEAR(e.ux, d.vx - d.omega * (yc - d.y), 1e-16);
    EXPECT_NEAR(e.uy, d.vy + d.omega * (xc - d.x), 1e-16);
  }
  // Across a periodic boundary the image's centre is used: X = 41.2 for the cells at x >= 36.
  SerialField p({true, false});
  const Disk e{1.2, 15.3, 4.5, 0.01, -0.02, 0.003};
  p.field.build({e});
  int images = 0;
  for (const auto& c : p.field.cells()) {
    const double X = c.x >= 20 ? e.x + NX : e.x;
    images += c.x >= 20;
    const auto& en = p.field.entries()[c.first];
    EXPECT_NEAR(en.ux, e.vx - e.omega * (c.y + 0.5 - e.y), 1e-16);
    EXPECT_NEAR(en.uy, e.vy + e.omega * (c.x + 0.5 - X), 1e-16);
  }
  EXPECT_GT(images, 0);
}

TEST(SolidField, CellsAreSortedAndEntriesPointAtTheirDisks) {
  // Six disks, some overlapping, some across the periodic x boundary or clipped in y.
  const std::vector<Disk> disks = {{5.5, 5.5, 3.2, 0.01, 0.0, 0.001},  {8.1, 7.0, 2.5, 0, 0.02, 0},
                                   {38.7, 20.2, 4.1, -0.01, 0, 0.002}, {1.0, 22.0, 2.0},
                                   {20.0, 28.9, 3.3, 0, 0, -0.004},    {21.7, 27.5, 0.4}};
  for (const auto periodic : {std::array<bool, 2>{true, false}, {false, false}, {true, true}}) {
    SerialField s(periodic);
    s.field.build(disks);
    checkAgainstBruteForce(s.field, s.lattice, disks, periodic);
  }
}

TEST(SolidField, FractionsOfAPartAndTheCellsOfLayersAreThoseOfTheWholeField) {
  // The part-by-part reads (the checks and writers that go a slab at a time) give what
  // fraction(x, y) and the sorted cell list give node by node: slabs of rows, a box off the
  // edges, a single row, an empty part.
  SerialField s({true, false});
  s.field.build({{15.0, 15.0, 5.0}, {16.5, 15.5, 5.0}, {38.7, 20.2, 4.1}, {1.0, 22.0, 2.0}});
  for (const Box part : {Box{0, 0, NX, NY, 0, 1}, Box{0, 7, NX, 5, 0, 1}, Box{11, 9, 13, 14, 0, 1},
                         Box{0, 20, NX, 1, 0, 1}, Box{0, 3, NX, 0, 0, 1}}) {
    std::vector<double> f(std::size_t(part.cells()), -1.0);
    s.field.fractions(part, f.data());
    for (int y = 0; y < part.ny; ++y) {
      for (int x = 0; x < part.nx; ++x) {
        ASSERT_EQ(f[std::size_t(x) + std::size_t(part.nx) * std::size_t(y)],
                  s.field.fraction(part.x0 + x, part.y0 + y))
            << x << ", " << y;
      }
    }
    const auto [first, last] = s.field.layerCells(part.y0, part.ny);
    long inside = 0;
    for (const auto& c : s.field.cells()) inside += c.y >= part.y0 && c.y < part.y0 + part.ny;
    EXPECT_EQ(last - first, inside);
    for (auto c = first; c != last; ++c) EXPECT_TRUE(c->y >= part.y0 && c->y < part.y0 + part.ny);
  }
}

TEST(SolidField, RebuildingLeavesNoStaleCellsAndReusesStorage) {
  SerialField s({true, true}), fresh({true, true});
  const Disk a{10.3, 12.7, 4.0}, moved{27.1, 16.4, 4.0};
  s.field.build({a});
  s.field.build({moved});
  fresh.field.build({moved});
  ASSERT_EQ(s.field.cells().size(), fresh.field.cells().size());
  for (std::size_t k = 0; k < s.field.cells().size(); ++k) {
    const auto &c = s.field.cells()[k], &f = fresh.field.cells()[k];
    EXPECT_EQ(c.index, f.index);
    EXPECT_EQ(c.eps, f.eps);
    EXPECT_EQ(c.count, f.count);
    EXPECT_EQ(c.first, f.first);
  }
  EXPECT_EQ(s.field.entries().size(), fresh.field.entries().size());
  EXPECT_EQ(s.field.fraction(10, 12), 0.0);
  const auto field = s.field.fractionField();
  double sum = 0;
  for (const double e : field) sum += e;
  EXPECT_NEAR(sum, pi * 16.0, 1e-12 * pi * 16.0);

  // Once the sizes have settled, a rebuild with as many cells or fewer keeps the same storage.
  s.field.build({{20.0, 15.0, 8.0}});
  const auto* cells = s.field.cells().data();
  const auto* entries = s.field.entries().data();
  const std::size_t most = s.field.cells().size();
  for (const Disk& d : {Disk{20.0, 15.0, 8.0}, Disk{5.0, 5.0, 3.0}, Disk{20.5, 14.5, 7.5}}) {
    s.field.build({d});
    ASSERT_LE(s.field.cells().size(), most);
    EXPECT_EQ(s.field.cells().data(), cells);
    EXPECT_EQ(s.field.entries().data(), entries);
  }
}

// ------------------------------------------------------------------------------------------
// SolidField split over the ranks of MPI_COMM_WORLD (one rank under test_solid_field)
// ------------------------------------------------------------------------------------------

TEST(SolidFieldMpi, RanksTogetherGiveTheSingleRankField) {
  // Disks across the rank boundaries (x = 20 and y = 15 for two ranks), one across the
  // periodic corner, two overlapping (capped cells). Each cell is computed by exactly the same
  // arithmetic on whichever rank owns it, so the gathered field must equal the single-rank one
  // bit for bit; the totals (summed in another order) agree to 1e-13 relative.
  const std::vector<Disk> disks = {
      {20.3, 14.6, 6.2, 0.01, 0, 0.002}, {24.9, 12.1, 4.0}, {39.2, 29.5, 3.3}, {19.5, 2.0, 1.7}};
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  for (const auto periodic : {std::array<bool, 2>{false, false}, {true, true}, {true, false}}) {
    SerialField single(periodic);
    single.field.build(disks);
    const auto reference = single.field.fractionField();
    const double refTotal = totalFraction(single.field);
    const double refCells = double(single.field.cells().size());
    const double refEntries = double(single.field.entries().size());
    for (int px = 1; px <= size; ++px) {
      if (size % px) continue;
      Decomposition d(MPI_COMM_WORLD, NX, NY, periodic, {px, size / px});
      Lattice lattice(d.local().nx, d.local().ny);
      SolidField f(d, lattice);
      f.build(disks);
      double sums[3] = {totalFraction(f), double(f.cells().size()), double(f.entries().size())};
      MPI_Allreduce(MPI_IN_PLACE, sums, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
      EXPECT_NEAR(sums[0], refTotal, 1e-13 * refTotal) << "grid " << px << " x " << size / px;
      EXPECT_EQ(sums[1], refCells) << "each covered cell must be counted once";
      EXPECT_EQ(sums[2], refEntries);
      for (const auto& c : f.cells()) {
        EXPECT_GE(c.x, 0);
        EXPECT_LT(c.x, d.local().nx);
        EXPECT_GE(c.y, 0);
        EXPECT_LT(c.y, d.local().ny);
        EXPECT_EQ(c.index, lattice.index(c.x, c.y));
      }
      const auto gathered = d.gather(f.fractionField());
      if (rank == 0) {
        ASSERT_EQ(gathered.size(), reference.size());
        int differing = 0;
        for (std::size_t k = 0; k < gathered.size(); ++k) differing += gathered[k] != reference[k];
        EXPECT_EQ(differing, 0) << "grid " << px << " x " << size / px;
        if (px == size && periodic[0]) {
          note("ranks vs single rank, relative difference of the total",
               std::abs(sums[0] - refTotal) / refTotal);
        }
      }
    }
  }
}

// The incremental rebuild: a disk that moved less than the tolerance keeps its cells and
// fractions (the version does not change) while its solid velocity follows it; one that moved
// more is mapped again, to exactly what a fresh field gives.
TEST(SolidField, IncrementalBuildRemapsOnlyDisksThatMoved) {
  SerialField s({true, false});
  std::vector<Disk> disks = {{10.3, 14.6, 5.2, 0.01, 0.0, 0.002},
                             {28.7, 12.1, 4.1, 0.0, -0.01, 0.0}};
  s.field.build(disks, 1e-3);
  const long version = s.field.version();
  const std::vector<double> before = s.field.fractionField();

  disks[0].x += 5e-4;  // under the tolerance
  disks[0].vx = 0.03;  // and a new velocity
  s.field.build(disks, 1e-3);
  EXPECT_EQ(s.field.version(), version);
  EXPECT_EQ(s.field.fractionField(), before);
  for (const auto& cell : s.field.cells()) {
    for (int k = cell.first; k < cell.first + cell.count; ++k) {
      const auto& e = s.field.entries()[std::size_t(k)];
      if (e.disk != 0) continue;
      EXPECT_DOUBLE_EQ(e.ux, 0.03 - 0.002 * (cell.y + 0.5 - disks[0].y));
      EXPECT_DOUBLE_EQ(e.uy, 0.002 * (cell.x + 0.5 - disks[0].x));
    }
  }

  disks[1].y += 0.3;  // beyond it: remapped, the other disk kept
  s.field.build(disks, 1e-3);
  EXPECT_GT(s.field.version(), version);
  SerialField fresh({true, false});
  std::vector<Disk> mapped = disks;
  mapped[0].x -= 5e-4;  // where disk 0 was last mapped
  fresh.field.build(mapped);
  EXPECT_EQ(s.field.fractionField(), fresh.field.fractionField());
  // Tolerance 0: any motion remaps.
  disks[0].x += 1e-9;
  s.field.build(disks);
  SerialField exact({true, false});
  exact.field.build(disks);
  EXPECT_EQ(s.field.fractionField(), exact.field.fractionField());
}
