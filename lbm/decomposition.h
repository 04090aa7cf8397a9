#pragma once
// Cartesian decomposition of the global nx x ny lattice over the ranks of a communicator.
// Each rank owns a rectangular block of nodes; node (i, j) of the global lattice sits at the
// cell centre ((i + 1/2) dx, (j + 1/2) dx). Periodic axes wrap through the communicator.

#include <mpi.h>

#include <array>
#include <vector>

namespace lbdem::lbm {

// A rectangle of lattice nodes in global indices: [x0, x0 + nx) x [y0, y0 + ny).
struct Box {
  int x0 = 0, y0 = 0, nx = 0, ny = 0;
  long cells() const { return long(nx) * long(ny); }
};

// Sides of the rectangular domain, in the order used by every per-side array.
enum class Side { Left = 0, Right = 1, Bottom = 2, Top = 3 };
inline constexpr std::array<Side, 4> allSides = {Side::Left, Side::Right, Side::Bottom, Side::Top};
const char* sideName(Side s);

class Decomposition {
 public:
  // grid = {px, py} ranks along x and y; {0, 0} chooses the split with the shortest halo.
  Decomposition(MPI_Comm comm, int nx, int ny, std::array<bool, 2> periodic,
                std::array<int, 2> grid = {0, 0});
  ~Decomposition();
  Decomposition(const Decomposition&) = delete;
  Decomposition& operator=(const Decomposition&) = delete;

  MPI_Comm comm() const { return cart_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  int globalNx() const { return nx_; }
  int globalNy() const { return ny_; }
  const Box& local() const { return local_; }
  std::array<int, 2> grid() const { return dims_; }
  std::array<bool, 2> periodic() const { return periodic_; }

  // Rank across a side (MPI_PROC_NULL at a non-periodic domain edge).
  int neighbour(Side s) const { return neighbour_[static_cast<int>(s)]; }
  // Whether this rank's block touches the given side of the global domain.
  bool touches(Side s) const;

  // Gathers a local-block field (x fastest) into the global row-major field on rank 0
  // (empty elsewhere).
  std::vector<double> gather(const std::vector<double>& local) const;

  // Balanced split of n nodes over p parts: the start of part k.
  static int splitStart(int n, int p, int k) { return int((long(n) * k) / p); }

 private:
  MPI_Comm cart_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  int nx_ = 0, ny_ = 0;
  std::array<int, 2> dims_{1, 1};
  std::array<int, 2> coords_{0, 0};
  std::array<bool, 2> periodic_{false, false};
  std::array<int, 4> neighbour_{};
  Box local_;
};

}  // namespace lbdem::lbm
