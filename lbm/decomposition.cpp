#include "decomposition.h"

#include <fmt/format.h>

#include <limits>
#include <stdexcept>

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
  }
  return "?";
}

namespace {

// The px x py = size split with the least halo per rank (px * ny + py * nx), blocks at least
// 2 nodes wide.
std::array<int, 2> chooseGrid(int size, int nx, int ny) {
  std::array<int, 2> best{0, 0};
  double bestCost = std::numeric_limits<double>::max();
  for (int px = 1; px <= size; ++px) {
    if (size % px) continue;
    const int py = size / px;
    if (nx / px < 2 || ny / py < 2) continue;
    const double cost = double(px) * ny + double(py) * nx;
    if (cost < bestCost) {
      bestCost = cost;
      best = {px, py};
    }
  }
  if (best[0] == 0) {
    throw std::invalid_argument(fmt::format(
        "cannot split a {} x {} lattice over {} ranks (blocks need 2 nodes)", nx, ny, size));
  }
  return best;
}

}  // namespace

Decomposition::Decomposition(MPI_Comm comm, int nx, int ny, std::array<bool, 2> periodic,
                             std::array<int, 2> grid)
    : nx_(nx), ny_(ny), periodic_(periodic) {
  MPI_Comm_size(comm, &size_);
  if (grid[0] <= 0 || grid[1] <= 0) {
    dims_ = chooseGrid(size_, nx, ny);
  } else {
    if (grid[0] * grid[1] != size_) {
      throw std::invalid_argument(
          fmt::format("parallel.grid = [{}, {}] needs {} ranks but {} were started", grid[0],
                      grid[1], grid[0] * grid[1], size_));
    }
    if (nx / grid[0] < 2 || ny / grid[1] < 2) {
      throw std::invalid_argument(
          fmt::format("parallel.grid = [{}, {}] leaves blocks under 2 nodes on a {} x {} lattice",
                      grid[0], grid[1], nx, ny));
    }
    dims_ = grid;
  }
  // Column-major rank order would also do; MPI_Cart_create with reorder = 0 keeps ranks
  // as started so that rank 0 of the world is rank 0 here.
  int dims[2] = {dims_[0], dims_[1]};
  int periods[2] = {periodic_[0], periodic_[1]};
  MPI_Cart_create(comm, 2, dims, periods, 0, &cart_);
  MPI_Comm_rank(cart_, &rank_);
  int coords[2];
  MPI_Cart_coords(cart_, rank_, 2, coords);
  coords_ = {coords[0], coords[1]};
  MPI_Cart_shift(cart_, 0, 1, &neighbour_[0], &neighbour_[1]);
  MPI_Cart_shift(cart_, 1, 1, &neighbour_[2], &neighbour_[3]);

  local_.x0 = splitStart(nx, dims_[0], coords_[0]);
  local_.nx = splitStart(nx, dims_[0], coords_[0] + 1) - local_.x0;
  local_.y0 = splitStart(ny, dims_[1], coords_[1]);
  local_.ny = splitStart(ny, dims_[1], coords_[1] + 1) - local_.y0;
}

Decomposition::~Decomposition() {
  if (cart_ != MPI_COMM_NULL) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Comm_free(&cart_);
  }
}

bool Decomposition::touches(Side s) const {
  switch (s) {
    case Side::Left:
      return coords_[0] == 0;
    case Side::Right:
      return coords_[0] == dims_[0] - 1;
    case Side::Bottom:
      return coords_[1] == 0;
    case Side::Top:
      return coords_[1] == dims_[1] - 1;
  }
  return false;
}

std::vector<double> Decomposition::gather(const std::vector<double>& local) const {
  const int box[4] = {local_.x0, local_.y0, local_.nx, local_.ny};
  std::vector<int> boxes(rank_ == 0 ? 4 * size_ : 0);
  MPI_Gather(box, 4, MPI_INT, boxes.data(), 4, MPI_INT, 0, cart_);
  std::vector<int> counts(size_), displs(size_);
  if (rank_ == 0) {
    int offset = 0;
    for (int r = 0; r < size_; ++r) {
      counts[r] = boxes[4 * r + 2] * boxes[4 * r + 3];
      displs[r] = offset;
      offset += counts[r];
    }
  }
  std::vector<double> packed(rank_ == 0 ? std::size_t(nx_) * ny_ : 0);
  MPI_Gatherv(local.data(), int(local.size()), MPI_DOUBLE, packed.data(), counts.data(),
              displs.data(), MPI_DOUBLE, 0, cart_);
  if (rank_ != 0) return {};
  std::vector<double> global(std::size_t(nx_) * ny_);
  for (int r = 0; r < size_; ++r) {
    const int x0 = boxes[4 * r], y0 = boxes[4 * r + 1], bx = boxes[4 * r + 2],
              by = boxes[4 * r + 3];
    for (int y = 0; y < by; ++y) {
      for (int x = 0; x < bx; ++x) {
        global[std::size_t(x0 + x) + std::size_t(y0 + y) * nx_] =
            packed[std::size_t(displs[r]) + std::size_t(x) + std::size_t(y) * bx];
      }
    }
  }
  return global;
}

}  // namespace lbdem::lbm
