#include "decomposition.h"

#include <fmt/format.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace lbdem::lbm {

const char* sideName(Side s) {
  switch (s) {
    case Side::Left:
      return "left";
    case Side::Right:
      return "right";
    case Side::Bottom:
      return "bottom";
    case Side::Top:
      return "top";
    case Side::Back:
      return "back";
    case Side::Front:
      return "front";
  }
  return "?";
}

namespace {

// "nx x ny" or "nx x ny x nz".
std::string sizeText(const std::array<int, 3>& n, int dimension) {
  return dimension == 2 ? fmt::format("{} x {}", n[0], n[1])
                        : fmt::format("{} x {} x {}", n[0], n[1], n[2]);
}

// The split with the least halo (Decomposition::leastHaloGrid); throws where none fits.
std::array<int, 3> chooseGrid(int size, std::array<int, 3> n, int dimension) {
  const std::array<int, 3> best = Decomposition::leastHaloGrid(size, n, dimension);
  if (best[0] == 0) {
    throw std::invalid_argument(
        fmt::format("cannot split a {} lattice over {} ranks (blocks need 2 nodes)",
                    sizeText(n, dimension), size));
  }
  return best;
}

std::string gridText(const std::array<int, 3>& g, int dimension) {
  return dimension == 2 ? fmt::format("[{}, {}]", g[0], g[1])
                        : fmt::format("[{}, {}, {}]", g[0], g[1], g[2]);
}

}  // namespace

std::array<int, 3> Decomposition::leastHaloGrid(int size, std::array<int, 3> n, int dimension) {
  std::array<int, 3> best{0, 0, 0};
  double bestCost = std::numeric_limits<double>::max();
  for (int px = 1; px <= size; ++px) {
    if (size % px) continue;
    for (int py = 1; py <= size / px; ++py) {
      if ((size / px) % py) continue;
      const int pz = size / px / py;
      if (dimension == 2 && pz != 1) continue;
      if (n[0] / px < 2 || n[1] / py < 2 || (dimension == 3 && n[2] / pz < 2)) continue;
      const double cost = double(px) * n[1] * n[2] + double(py) * n[0] * n[2] +
                          (dimension == 3 ? double(pz) * n[0] * n[1] : 0.0);
      if (cost < bestCost) {
        bestCost = cost;
        best = {px, py, pz};
      }
    }
  }
  return best;
}

Decomposition::Decomposition(MPI_Comm comm, int nx, int ny, std::array<bool, 2> periodic,
                             std::array<int, 2> grid)
    : dimension_(2), n_{nx, ny, 1}, periodic_{periodic[0], periodic[1], false} {
  MPI_Comm_size(comm, &size_);
  dims_ = {grid[0], grid[1], 1};
  create(comm);
}

Decomposition::Decomposition(MPI_Comm comm, std::array<int, 3> n, std::array<bool, 3> periodic,
                             std::array<int, 3> grid)
    : dimension_(3), n_(n), periodic_(periodic) {
  MPI_Comm_size(comm, &size_);
  dims_ = grid;
  create(comm);
}

void Decomposition::create(MPI_Comm comm) {
  const int d = dimension_;
  bool chosen = true;
  for (int a = 0; a < d; ++a) chosen = chosen && dims_[a] > 0;
  if (!chosen) {
    dims_ = chooseGrid(size_, n_, d);
  } else {
    const int ranks = dims_[0] * dims_[1] * dims_[2];
    if (ranks != size_) {
      throw std::invalid_argument(
          fmt::format("parallel.grid = {} needs {} ranks but {} were started", gridText(dims_, d),
                      ranks, size_));
    }
    for (int a = 0; a < d; ++a) {
      if (n_[a] / dims_[a] < 2) {
        throw std::invalid_argument(
            fmt::format("parallel.grid = {} leaves blocks under 2 nodes on a {} lattice",
                        gridText(dims_, d), sizeText(n_, d)));
      }
    }
  }
  // Column-major rank order would also do; MPI_Cart_create with reorder = 0 keeps ranks
  // as started so that rank 0 of the world is rank 0 here.
  int dims[3] = {dims_[0], dims_[1], dims_[2]};
  int periods[3] = {periodic_[0], periodic_[1], periodic_[2]};
  MPI_Cart_create(comm, d, dims, periods, 0, &cart_);
  MPI_Comm_rank(cart_, &rank_);
  int coords[3] = {0, 0, 0};
  MPI_Cart_coords(cart_, rank_, d, coords);
  coords_ = {coords[0], coords[1], coords[2]};
  for (int a = 0; a < d; ++a)
    MPI_Cart_shift(cart_, a, 1, &neighbour_[2 * a], &neighbour_[2 * a + 1]);

  local_.x0 = splitStart(n_[0], dims_[0], coords_[0]);
  local_.nx = splitStart(n_[0], dims_[0], coords_[0] + 1) - local_.x0;
  local_.y0 = splitStart(n_[1], dims_[1], coords_[1]);
  local_.ny = splitStart(n_[1], dims_[1], coords_[1] + 1) - local_.y0;
  local_.z0 = splitStart(n_[2], dims_[2], coords_[2]);
  local_.nz = splitStart(n_[2], dims_[2], coords_[2] + 1) - local_.z0;
}

Decomposition::~Decomposition() {
  if (cart_ != MPI_COMM_NULL) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Comm_free(&cart_);
  }
}

bool Decomposition::touches(Side s) const {
  const int a = axisOf(s);
  if (a >= dimension_) return false;
  return endOf(s) < 0 ? coords_[a] == 0 : coords_[a] == dims_[a] - 1;
}

std::vector<double> Decomposition::gather(const std::vector<double>& local) const {
  const int box[6] = {local_.x0, local_.y0, local_.z0, local_.nx, local_.ny, local_.nz};
  std::vector<int> boxes(rank_ == 0 ? 6 * size_ : 0);
  MPI_Gather(box, 6, MPI_INT, boxes.data(), 6, MPI_INT, 0, cart_);
  std::vector<int> counts(size_), displs(size_);
  if (rank_ == 0) {
    int offset = 0;
    for (int r = 0; r < size_; ++r) {
      counts[r] = boxes[6 * r + 3] * boxes[6 * r + 4] * boxes[6 * r + 5];
      displs[r] = offset;
      offset += counts[r];
    }
  }
  const std::size_t nx = n_[0], ny = n_[1];
  std::vector<double> packed(rank_ == 0 ? std::size_t(globalCells()) : 0);
  MPI_Gatherv(local.data(), int(local.size()), MPI_DOUBLE, packed.data(), counts.data(),
              displs.data(), MPI_DOUBLE, 0, cart_);
  if (rank_ != 0) return {};
  std::vector<double> global(static_cast<std::size_t>(globalCells()));
  for (int r = 0; r < size_; ++r) {
    const int* b = &boxes[6 * r];
    std::size_t k = std::size_t(displs[r]);
    for (int z = 0; z < b[5]; ++z) {
      for (int y = 0; y < b[4]; ++y) {
        for (int x = 0; x < b[3]; ++x, ++k) {
          global[std::size_t(b[0] + x) +
                 (std::size_t(b[1] + y) + std::size_t(b[2] + z) * ny) * nx] = packed[k];
        }
      }
    }
  }
  return global;
}

}  // namespace lbdem::lbm
