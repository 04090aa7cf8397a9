// Checkpoint files: parallel HDF5, one global dataset per array.
#include "checkpoint.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <system_error>

#include "checked_write.h"
#include "hdf5_util.h"

namespace lbdem::io {

namespace fs = std::filesystem;
using detail::agree;
using detail::check;
using detail::Handle;
using detail::scalarAttribute;
using detail::stringAttribute;

namespace {

std::string readStringAttribute(hid_t object, const std::string& name, const fs::path& file) {
  Handle attr(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), file, ("H5Aopen " + name).c_str()),
              H5Aclose);
  Handle type(check(H5Aget_type(attr.get()), file, "H5Aget_type"), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw std::runtime_error(fmt::format("{}: {} is not a text", file.string(), name));
  std::string value(H5Tget_size(type.get()), '\0');
  check(H5Aread(attr.get(), type.get(), value.data()), file, ("H5Aread " + name).c_str());
  while (!value.empty() && value.back() == '\0') value.pop_back();
  return value;
}

// "nx x ny" (2D) or "nx x ny x nz" (3D), as the messages name a lattice.
std::string latticeText(int nx, int ny, int nz) {
  return nz > 1 ? fmt::format("{} x {} x {}", nx, ny, nz) : fmt::format("{} x {}", nx, ny);
}

}  // namespace

void writeCheckpointFile(MPI_Comm comm, const fs::path& path, const GridGeometry& grid,
                         const lbm::Box& box, const CheckpointContents& contents) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const fs::path tmp = fs::path(path.string() + ".tmp");
  std::string error;
  silenceLibraryErrors();
  try {
    Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), tmp, "H5Pcreate"), H5Pclose);
    check(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), tmp, "H5Pset_fapl_mpio");
    Handle file(
        check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), tmp, "H5Fcreate"),
        H5Fclose);
    for (const CellField& f : contents.arrays)
      detail::writeField(file.get(), f, grid, box, tmp, true);
    const int format = kCheckpointFormat, nx = grid.nx, ny = grid.ny;
    scalarAttribute(file.get(), "format", H5T_STD_I32LE, H5T_NATIVE_INT, &format, tmp);
    scalarAttribute(file.get(), "nx", H5T_STD_I32LE, H5T_NATIVE_INT, &nx, tmp);
    scalarAttribute(file.get(), "ny", H5T_STD_I32LE, H5T_NATIVE_INT, &ny, tmp);
    if (grid.is3d())
      scalarAttribute(file.get(), "nz", H5T_STD_I32LE, H5T_NATIVE_INT, &grid.nz, tmp);
    for (const auto& [name, value] : contents.numbers) {
      scalarAttribute(file.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, tmp);
    }
    for (const auto& [name, value] : contents.texts) stringAttribute(file.get(), name, value, tmp);
    check(file.close(), tmp, "H5Fclose");
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  int ok = error.empty() ? 1 : 0, allOk = 0;
  MPI_Allreduce(&ok, &allOk, 1, MPI_INT, MPI_LAND, comm);
  if (allOk && rank == 0) {
    try {
      commitFile(tmp, path);
    } catch (const WriteError& e) {
      error = e.what();
    }
  }
  if (!allOk && rank == 0) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
  }
  agree(comm, error);
}

CheckpointReader::CheckpointReader(MPI_Comm comm, const fs::path& path, const GridGeometry& grid,
                                   const lbm::Box& local)
    : comm_(comm), path_(path), grid_(grid), local_(local) {
  std::string error;
  if (!fs::is_regular_file(path)) error = fmt::format("{}: no such checkpoint file", path.string());
  agree(comm, error);
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), path, "H5Pcreate"), H5Pclose);
  check(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), path, "H5Pset_fapl_mpio");
  // HDF5 prints its own error stack on failure; the message below says what it means.
  H5E_auto2_t handler;
  void* data;
  H5Eget_auto2(H5E_DEFAULT, &handler, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  H5Eset_auto2(H5E_DEFAULT, handler, data);
  if (file_ < 0)
    error =
        fmt::format("{}: not an HDF5 file (an incomplete or damaged checkpoint)", path.string());
  agree(comm, error);
  try {
    checkHeader(grid);
  } catch (...) {
    // The destructor does not run for a constructor that throws; every rank closes here
    // (collectively: agree() throws on all of them).
    H5Fclose(hid_t(file_));
    file_ = -1;
    throw;
  }
}

// Checks the format and lattice size attributes against the case's grid (collective).
void CheckpointReader::checkHeader(const GridGeometry& grid) {
  const fs::path& path = path_;
  std::string error;
  if (H5Aexists(hid_t(file_), "format") <= 0) {
    error = fmt::format("{}: no format attribute: not an lbdem checkpoint", path.string());
  } else {
    int format = 0, nx = 0, ny = 0, nz = 1;
    auto readInt = [&](const char* name, int& out) {
      if (H5Aexists(hid_t(file_), name) <= 0) return false;
      Handle a(H5Aopen(hid_t(file_), name, H5P_DEFAULT), H5Aclose);
      return a.get() >= 0 && H5Aread(a.get(), H5T_NATIVE_INT, &out) >= 0;
    };
    if (!readInt("format", format) || format != kCheckpointFormat) {
      error = fmt::format("{}: checkpoint format {}, this lbdem reads format {}", path.string(),
                          format, kCheckpointFormat);
    } else if (!readInt("nx", nx) || !readInt("ny", ny) ||
               (H5Aexists(hid_t(file_), "nz") > 0 && !readInt("nz", nz))) {
      error =
          fmt::format("{}: the checkpoint's lattice size is missing or unreadable", path.string());
    } else if ((nz > 1) != grid.is3d()) {
      error = fmt::format("{}: a {} checkpoint ({}), the case is {} ({})", path.string(),
                          nz > 1 ? "3D" : "2D", latticeText(nx, ny, nz), grid.is3d() ? "3D" : "2D",
                          latticeText(grid.nx, grid.ny, grid.nz));
    } else if (nx != grid.nx || ny != grid.ny || nz != grid.nz) {
      error = fmt::format("{}: a checkpoint of a {} lattice, the case has {}", path.string(),
                          latticeText(nx, ny, nz), latticeText(grid.nx, grid.ny, grid.nz));
    }
  }
  agree(comm_, error);
}

CheckpointReader::~CheckpointReader() {
  if (file_ >= 0) H5Fclose(hid_t(file_));
}

bool CheckpointReader::has(const std::string& name) const {
  return file_ >= 0 && H5Aexists(hid_t(file_), name.c_str()) > 0;
}

double CheckpointReader::number(const std::string& name) const {
  if (!has(name))
    throw std::runtime_error(fmt::format("{}: the checkpoint has no {}", path_.string(), name));
  Handle a(check(H5Aopen(hid_t(file_), name.c_str(), H5P_DEFAULT), path_, "H5Aopen"), H5Aclose);
  double value = 0.0;
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &value), path_, ("H5Aread " + name).c_str());
  return value;
}

std::string CheckpointReader::text(const std::string& name) const {
  if (!has(name))
    throw std::runtime_error(fmt::format("{}: the checkpoint has no {}", path_.string(), name));
  return readStringAttribute(hid_t(file_), name, path_);
}

bool CheckpointReader::hasArray(const std::string& name) const {
  return file_ >= 0 && H5Lexists(hid_t(file_), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<double> CheckpointReader::array(const std::string& name, int components) const {
  std::vector<double> out(std::size_t(local_.cells()) * std::size_t(components));
  readBlock(name, components, -1, out.data());
  return out;
}

void CheckpointReader::arrayComponent(const std::string& name, int components, int component,
                                      double* values) const {
  if (component < 0 || component >= components) {
    throw std::invalid_argument(fmt::format("{}: array {}: no component {} of {}", path_.string(),
                                            name, component, components));
  }
  readBlock(name, components, component, values);
}

void CheckpointReader::readBlock(const std::string& name, int components, int component,
                                 double* values) const {
  std::string error;
  if (H5Lexists(hid_t(file_), name.c_str(), H5P_DEFAULT) <= 0) {
    error = fmt::format("{}: the checkpoint has no array {}", path_.string(), name);
  }
  agree(comm_, error);
  Handle dset(
      check(H5Dopen2(hid_t(file_), name.c_str(), H5P_DEFAULT), path_, ("H5Dopen2 " + name).c_str()),
      H5Dclose);
  Handle fileSpace(check(H5Dget_space(dset.get()), path_, "H5Dget_space"), H5Sclose);
  detail::BlockShape shape = detail::blockShape(grid_, local_, components, true);
  hsize_t dims[4] = {0, 0, 0, 0};
  const int ndims = H5Sget_simple_extent_ndims(fileSpace.get());
  bool match = ndims == shape.rank &&
               H5Sget_simple_extent_dims(fileSpace.get(), dims, nullptr) == shape.rank;
  for (int k = 0; match && k < shape.rank; ++k) match = dims[k] == shape.dims[k];
  if (!match) {
    error = fmt::format("{}: array {} is not {} x {}", path_.string(), name,
                        grid_.is3d() ? fmt::format("{} x {} x {}", grid_.nz, grid_.ny, grid_.nx)
                                     : fmt::format("{} x {}", grid_.ny, grid_.nx),
                        components);
  }
  agree(comm_, error);
  // One component: the block one value wide along the last (components') axis, which the
  // buffer, one value per node with x fastest, matches.
  if (component >= 0) {
    shape.start[shape.rank - 1] = hsize_t(component);
    shape.count[shape.rank - 1] = 1;
  }
  check(H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, shape.start, nullptr, shape.count,
                            nullptr),
        path_, "H5Sselect_hyperslab");
  Handle memSpace(
      check(H5Screate_simple(shape.rank, shape.count, nullptr), path_, "H5Screate_simple"),
      H5Sclose);
  Handle dxpl(check(H5Pcreate(H5P_DATASET_XFER), path_, "H5Pcreate"), H5Pclose);
  check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), path_, "H5Pset_dxpl_mpio");
  check(H5Dread(dset.get(), H5T_NATIVE_DOUBLE, memSpace.get(), fileSpace.get(), dxpl.get(), values),
        path_, ("H5Dread " + name).c_str());
}

}  // namespace lbdem::io
