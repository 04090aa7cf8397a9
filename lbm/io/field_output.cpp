// What the field writers share: the block of the grid they write.
#include "field_output.h"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

namespace lbdem::io::detail {

BlockWriter::BlockWriter(const char* writer, MPI_Comm comm, std::filesystem::path dir,
                         std::string name, GridGeometry grid, lbm::Box local)
    : comm_(comm), dir_(std::move(dir)), name_(std::move(name)), grid_(grid), local_(local) {
  if (grid_.nz < 1) {
    throw std::invalid_argument(fmt::format("{}: lattice nz = {} (1 for 2D)", writer, grid_.nz));
  }
  if (local_.nx < 1 || local_.ny < 1 || local_.x0 < 0 || local_.y0 < 0 ||
      local_.x0 + local_.nx > grid_.nx || local_.y0 + local_.ny > grid_.ny) {
    throw std::invalid_argument(fmt::format(
        "{}: block [{}, {}) x [{}, {}) is empty or outside the {} x {} lattice", writer, local_.x0,
        local_.x0 + local_.nx, local_.y0, local_.y0 + local_.ny, grid_.nx, grid_.ny));
  }
  if (local_.nz < 1 || local_.z0 < 0 || local_.z0 + local_.nz > grid_.nz) {
    throw std::invalid_argument(
        fmt::format("{}: block [{}, {}) along z is empty or outside the lattice's {} layers",
                    writer, local_.z0, local_.z0 + local_.nz, grid_.nz));
  }
}

}  // namespace lbdem::io::detail
