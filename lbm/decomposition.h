#pragma once
// Cartesian decomposition of the global nx x ny (x nz) lattice over the ranks of a
// communicator. Each rank owns a rectangular block of nodes; node (i, j, k) of the global
// lattice sits at the cell centre ((i + 1/2) dx, (j + 1/2) dx, (k + 1/2) dx). Periodic axes
// wrap through the communicator. A 2D decomposition has nz = 1 and no z sides.

#include <mpi.h>

#include <array>
#include <vector>

namespace lbdem::lbm {

// A box of lattice nodes in global indices: [x0, x0 + nx) x [y0, y0 + ny) x [z0, z0 + nz).
struct Box {
  int x0 = 0, y0 = 0, nx = 0, ny = 0;
  int z0 = 0, nz = 1;
  long cells() const { return long(nx) * long(ny) * long(nz); }
  // The first node and the node count along an axis (0 x, 1 y, 2 z).
  int start(int axis) const { return axis == 0 ? x0 : axis == 1 ? y0 : z0; }
  int size(int axis) const { return axis == 0 ? nx : axis == 1 ? ny : nz; }
};

// Sides of the domain, in the order used by every per-side array: the four of the 2D domain,
// then the two faces normal to z (back at z = 0, front at z = depth) of a 3D one.
enum class Side { Left = 0, Right = 1, Bottom = 2, Top = 3, Back = 4, Front = 5 };
inline constexpr int kSides = 6;
inline constexpr std::array<Side, 4> allSides = {Side::Left, Side::Right, Side::Bottom, Side::Top};
const char* sideName(Side s);
// The side of the domain normal to `axis` (0 x, 1 y, 2 z) on its low or high end.
constexpr Side sideOf(int axis, bool high) { return Side(2 * axis + (high ? 1 : 0)); }
// The axis a side is normal to, and +1 on its high end, -1 on its low end.
constexpr int axisOf(Side s) { return int(s) / 2; }
constexpr int endOf(Side s) { return int(s) % 2 ? 1 : -1; }
// The unit normal of side s that points into the domain, as (x, y, z).
constexpr std::array<int, 3> inwardNormal(Side s) {
  std::array<int, 3> n{0, 0, 0};
  n[std::size_t(axisOf(s))] = -endOf(s);
  return n;
}
// The two axes along a face normal to `axis`, in x, y, z order (in 2D the second is z, which
// has a single plane of nodes).
constexpr std::array<int, 2> tangentialAxes(int axis) {
  return {axis == 0 ? 1 : 0, axis == 2 ? 1 : 2};
}

class Decomposition {
 public:
  // grid = {px, py} ranks along x and y; {0, 0} chooses the split with the shortest halo.
  Decomposition(MPI_Comm comm, int nx, int ny, std::array<bool, 2> periodic,
                std::array<int, 2> grid = {0, 0});
  // 3D: n = {nx, ny, nz}, grid = {px, py, pz} ({0, 0, 0}: the split with the least halo).
  Decomposition(MPI_Comm comm, std::array<int, 3> n, std::array<bool, 3> periodic,
                std::array<int, 3> grid = {0, 0, 0});
  ~Decomposition();
  Decomposition(const Decomposition&) = delete;
  Decomposition& operator=(const Decomposition&) = delete;

  MPI_Comm comm() const { return cart_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  int dimension() const { return dimension_; }
  int globalNx() const { return n_[0]; }
  int globalNy() const { return n_[1]; }
  int globalNz() const { return n_[2]; }
  int globalSize(int axis) const { return n_[axis]; }
  long globalCells() const { return long(n_[0]) * n_[1] * n_[2]; }
  const Box& local() const { return local_; }
  std::array<int, 2> grid() const { return {dims_[0], dims_[1]}; }
  std::array<int, 3> grid3() const { return dims_; }
  std::array<bool, 2> periodic() const { return {periodic_[0], periodic_[1]}; }
  bool periodicAxis(int axis) const { return periodic_[axis]; }

  // Rank across a side (MPI_PROC_NULL at a non-periodic domain edge, and across z in 2D).
  int neighbour(Side s) const { return neighbour_[static_cast<int>(s)]; }
  // Whether this rank's block touches the given side of the global domain (never a z side
  // in 2D).
  bool touches(Side s) const;

  // Gathers a local-block field (x fastest, then y, then z) into the global field on rank 0
  // (empty elsewhere).
  std::vector<double> gather(const std::vector<double>& local) const;

  // Balanced split of n nodes over p parts: the start of part k.
  static int splitStart(int n, int p, int k) { return int((long(n) * k) / p); }

  // The px x py (x pz) = size split of an n lattice with the least halo per rank (the sum over
  // the axes of the ranks along it times the face it cuts), blocks at least 2 nodes wide: the
  // split the constructors make for a grid of zeros; {0, 0, 0} when none fits.
  static std::array<int, 3> leastHaloGrid(int size, std::array<int, 3> n, int dimension);

 private:
  void create(MPI_Comm comm);
  MPI_Comm cart_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  int dimension_ = 2;
  std::array<int, 3> n_{0, 0, 1};
  std::array<int, 3> dims_{1, 1, 1};
  std::array<int, 3> coords_{0, 0, 0};
  std::array<bool, 3> periodic_{false, false, false};
  std::array<int, kSides> neighbour_{MPI_PROC_NULL, MPI_PROC_NULL, MPI_PROC_NULL,
                                     MPI_PROC_NULL, MPI_PROC_NULL, MPI_PROC_NULL};
  Box local_;
};

}  // namespace lbdem::lbm
