#pragma once
// HDF5 helpers shared by the writers of lbdem_io (internal): an owning handle, error checks
// that name the file, agreement among ranks, scalar and string attributes, a block of a
// global dataset (2D or 3D) written collectively.
#include <fmt/format.h>
#include <hdf5.h>
#include <mpi.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "checked_write.h"
#include "collective.h"
#include "field_output.h"

namespace lbdem::io::detail {
namespace fs = std::filesystem;

// Owns one HDF5 identifier and closes it with the matching H5?close function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  // Closes now (reporting failure), so that errors of H5Fclose are not lost in a destructor.
  herr_t close() { return id_ >= 0 ? close_(std::exchange(id_, -1)) : 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Throws, naming the file, when an HDF5 call returned a negative id or status.
// On a full file system the reason is the system's ("No space left on device"); HDF5 (over
// MPI-IO) does not keep errno, so otherwise the failed call is named.
template <typename T>
T check(T result, const fs::path& file, const char* what) {
  if (result < 0) {
    if (fileSystemFull(file)) throw WriteError(writeFailure(file, ENOSPC));
    throw WriteError(fmt::format("{}: HDF5 {} failed", file.string(), what));
  }
  return result;
}

// Throws on every rank when any rank reports failure (keeps collective calls in step).
inline void agree(MPI_Comm comm, const std::string& localError) {
  detail::agree(comm, localError, "HDF5");
}

// Writes a scalar attribute of the given file and memory types on an object.
inline void scalarAttribute(hid_t object, const std::string& name, hid_t fileType, hid_t memType,
                            const void* value, const fs::path& file) {
  Handle space(check(H5Screate(H5S_SCALAR), file, "H5Screate"), H5Sclose);
  Handle attr(
      check(H5Acreate2(object, name.c_str(), fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
            ("H5Acreate2 " + name).c_str()),
      H5Aclose);
  check(H5Awrite(attr.get(), memType, value), file, ("H5Awrite " + name).c_str());
  check(attr.close(), file, "H5Aclose");
}

// Writes a fixed-length, null-terminated string attribute on an object.
inline void stringAttribute(hid_t object, const std::string& name, const std::string& value,
                            const fs::path& file) {
  Handle type(check(H5Tcopy(H5T_C_S1), file, "H5Tcopy"), H5Tclose);
  check(H5Tset_size(type.get(), value.size() + 1), file, "H5Tset_size");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), file, "H5Tset_strpad");
  scalarAttribute(object, name, type.get(), type.get(), value.c_str(), file);
}

// The shape of a global field dataset and of one block's hyperslab in it: [ny][nx][components]
// in 2D, [nz][ny][nx][components] in 3D (grid.nz > 1), the component axis dropped for a scalar
// unless componentAxis.
struct BlockShape {
  int rank = 0;
  hsize_t dims[4] = {0, 0, 0, 0}, start[4] = {0, 0, 0, 0}, count[4] = {0, 0, 0, 0};
};

inline BlockShape blockShape(const GridGeometry& grid, const lbm::Box& box, int components,
                             bool componentAxis) {
  BlockShape s;
  auto axis = [&s](int global, int first, int size) {
    s.dims[s.rank] = hsize_t(global);
    s.start[s.rank] = hsize_t(first);
    s.count[s.rank] = hsize_t(size);
    ++s.rank;
  };
  if (grid.is3d()) axis(grid.nz, box.z0, box.nz);
  axis(grid.ny, box.y0, box.ny);
  axis(grid.nx, box.x0, box.nx);
  if (components != 1 || componentAxis) axis(components, 0, components);
  return s;
}

// Selects in `space` (a field dataset, `shape` its block) rows [first, last) of the block, a row
// being the block's nx nodes at one (y, z), the rows in the block's order (y fastest): in 3D up
// to three boxes (the end of a layer, whole layers, the start of one), one box in 2D. An empty
// range selects nothing.
inline void selectRows(hid_t space, const BlockShape& shape, bool is3d, long first, long last,
                       const fs::path& file) {
  if (first >= last) {
    check(H5Sselect_none(space), file, "H5Sselect_none");
    return;
  }
  const int y = is3d ? 1 : 0;
  const long ny = long(shape.count[y]);
  H5S_seloper_t op = H5S_SELECT_SET;
  auto add = [&](long z, long layers, long y0, long rows) {
    if (layers <= 0 || rows <= 0) return;
    hsize_t start[4], count[4];
    std::copy(shape.start, shape.start + 4, start);
    std::copy(shape.count, shape.count + 4, count);
    if (is3d) {
      start[0] += hsize_t(z);
      count[0] = hsize_t(layers);
    }
    start[y] += hsize_t(y0);
    count[y] = hsize_t(rows);
    check(H5Sselect_hyperslab(space, op, start, nullptr, count, nullptr), file,
          "H5Sselect_hyperslab");
    op = H5S_SELECT_OR;
  };
  const long z0 = first / ny, z1 = (last - 1) / ny;
  if (z0 == z1) {
    add(z0, 1, first % ny, last - first);
  } else {
    add(z0, 1, first % ny, ny - first % ny);
    add(z0 + 1, z1 - z0 - 1, 0, ny);
    add(z1, 1, 0, (last - 1) % ny + 1);
  }
}

// Writes this rank's block of a field given by fill (collective). The file's order interleaves
// the components of each node, fill gives one component of the whole block: the block goes in
// `components` parts of its rows, each gathered from the components into a buffer in the
// file's order and written as one selection, which keeps the writes to the file contiguous
// (a write per value, component by component, is many times slower over MPI-IO and its
// failures are noisy). Beside the lattice this holds two values per node (one component and a
// part's buffer); fill runs components^2 times. Every rank makes the same number of writes,
// with an empty selection where its block has fewer rows than parts.
inline void writeFilled(hid_t dset, hid_t dxpl, const CellField& f, const GridGeometry& grid,
                        const lbm::Box& box, const fs::path& file, const BlockShape& shape) {
  Handle fileSpace(check(H5Dget_space(dset), file, "H5Dget_space"), H5Sclose);
  const std::size_t nodes = std::size_t(box.cells()), q = std::size_t(f.components);
  const long rows = long(box.ny) * long(box.nz);
  const long nx = box.nx;
  std::vector<double> component(nodes);
  if (q == 1) {
    f.fill(0, component.data());
    selectRows(fileSpace.get(), shape, grid.is3d(), 0, rows, file);
    const hsize_t n = nodes;
    Handle memSpace(check(H5Screate_simple(1, &n, nullptr), file, "H5Screate_simple"), H5Sclose);
    check(
        H5Dwrite(dset, H5T_NATIVE_DOUBLE, memSpace.get(), fileSpace.get(), dxpl, component.data()),
        file, ("H5Dwrite " + f.name).c_str());
    return;
  }
  const int parts = f.components;
  std::vector<double> part(std::size_t((rows + parts - 1) / parts) * std::size_t(nx) * q);
  for (int k = 0; k < parts; ++k) {
    const long first = rows * k / parts, last = rows * (k + 1) / parts;
    const std::size_t n0 = std::size_t(first * nx), n1 = std::size_t(last * nx);
    for (int c = 0; c < f.components && n1 > n0; ++c) {
      f.fill(c, component.data());
      for (std::size_t n = n0; n < n1; ++n) part[(n - n0) * q + std::size_t(c)] = component[n];
    }
    selectRows(fileSpace.get(), shape, grid.is3d(), first, last, file);
    const hsize_t values = std::max<hsize_t>(1, hsize_t((n1 - n0) * q));
    Handle memSpace(check(H5Screate_simple(1, &values, nullptr), file, "H5Screate_simple"),
                    H5Sclose);
    if (n1 == n0) check(H5Sselect_none(memSpace.get()), file, "H5Sselect_none");
    check(H5Dwrite(dset, H5T_NATIVE_DOUBLE, memSpace.get(), fileSpace.get(), dxpl, part.data()),
          file, ("H5Dwrite " + f.name).c_str());
  }
}

// Creates one field dataset (blockShape) with a "units" attribute and writes this rank's block
// of it collectively, from f.data or (f.fill) through writeFilled; either gives the same
// dataset.
inline void writeField(hid_t fileId, const CellField& f, const GridGeometry& grid,
                       const lbm::Box& box, const fs::path& file, bool componentAxis = false) {
  const BlockShape shape = blockShape(grid, box, f.components, componentAxis);

  Handle fileSpace(
      check(H5Screate_simple(shape.rank, shape.dims, nullptr), file, "H5Screate_simple"), H5Sclose);
  Handle dset(check(H5Dcreate2(fileId, f.name.c_str(), H5T_IEEE_F64LE, fileSpace.get(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    file, ("H5Dcreate2 " + f.name).c_str()),
              H5Dclose);
  Handle dxpl(check(H5Pcreate(H5P_DATASET_XFER), file, "H5Pcreate"), H5Pclose);
  check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), file, "H5Pset_dxpl_mpio");
  if (f.fill) {
    writeFilled(dset.get(), dxpl.get(), f, grid, box, file, shape);
  } else {
    check(H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, shape.start, nullptr, shape.count,
                              nullptr),
          file, "H5Sselect_hyperslab");
    Handle memSpace(
        check(H5Screate_simple(shape.rank, shape.count, nullptr), file, "H5Screate_simple"),
        H5Sclose);
    check(H5Dwrite(dset.get(), H5T_NATIVE_DOUBLE, memSpace.get(), fileSpace.get(), dxpl.get(),
                   f.data),
          file, ("H5Dwrite " + f.name).c_str());
  }
  stringAttribute(dset.get(), "units", f.units, file);
  check(dset.close(), file, "H5Dclose");
}

}  // namespace lbdem::io::detail
