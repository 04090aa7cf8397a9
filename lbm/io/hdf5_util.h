#pragma once
// HDF5 helpers shared by the writers of lbdem_io (internal): an owning handle, error checks
// that name the file, agreement among ranks, scalar and string attributes, a block of a
// global dataset (2D or 3D) written collectively.
#include <fmt/format.h>
#include <hdf5.h>
#include <mpi.h>

#include <cerrno>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>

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

// Creates one field dataset (blockShape) with a "units" attribute and writes this rank's block
// of it collectively.
inline void writeField(hid_t fileId, const CellField& f, const GridGeometry& grid,
                       const lbm::Box& box, const fs::path& file, bool componentAxis = false) {
  const BlockShape shape = blockShape(grid, box, f.components, componentAxis);

  Handle fileSpace(
      check(H5Screate_simple(shape.rank, shape.dims, nullptr), file, "H5Screate_simple"), H5Sclose);
  Handle dset(check(H5Dcreate2(fileId, f.name.c_str(), H5T_IEEE_F64LE, fileSpace.get(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    file, ("H5Dcreate2 " + f.name).c_str()),
              H5Dclose);
  check(H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, shape.start, nullptr, shape.count,
                            nullptr),
        file, "H5Sselect_hyperslab");
  Handle memSpace(
      check(H5Screate_simple(shape.rank, shape.count, nullptr), file, "H5Screate_simple"),
      H5Sclose);
  Handle dxpl(check(H5Pcreate(H5P_DATASET_XFER), file, "H5Pcreate"), H5Pclose);
  check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), file, "H5Pset_dxpl_mpio");
  check(
      H5Dwrite(dset.get(), H5T_NATIVE_DOUBLE, memSpace.get(), fileSpace.get(), dxpl.get(), f.data),
      file, ("H5Dwrite " + f.name).c_str());
  stringAttribute(dset.get(), "units", f.units, file);
  check(dset.close(), file, "H5Dclose");
}

}  // namespace lbdem::io::detail
