// Hdf5Fields: one HDF5 file per step, written collectively with parallel HDF5 (MPI-IO).

#include <fmt/format.h>
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "checked_write.h"
#include "field_output.h"
#include "hdf5_util.h"

namespace lbdem::io {

namespace fs = std::filesystem;
using detail::agree;
using detail::check;
using detail::Handle;
using detail::scalarAttribute;
using detail::stringAttribute;
using detail::writeField;

Hdf5Fields::Hdf5Fields(MPI_Comm comm, std::filesystem::path dir, std::string name,
                       GridGeometry grid, lbm::Box local)
    : BlockWriter("Hdf5Fields", comm, std::move(dir), std::move(name), grid, local) {}

std::filesystem::path Hdf5Fields::write(long step, double time,
                                        const std::vector<CellField>& fields,
                                        const std::map<std::string, double>& attributes) {
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  const fs::path path = dir_ / fmt::format("{}_{:08d}.h5", name_, step);
  const fs::path tmp = fs::path(path.string() + ".tmp");

  std::string error;
  for (const CellField& f : fields) {
    if (f.name.empty() || f.components < 1 || (!f.data && !f.fill)) {
      error = fmt::format("Hdf5Fields: field '{}' has no name, components or data ({})", f.name,
                          path.string());
    }
  }
  if (error.empty() && rank == 0) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) error = fmt::format("Hdf5Fields: cannot create {}: {}", dir_.string(), ec.message());
  }
  agree(comm_, error);

  silenceLibraryErrors();
  try {
    Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), tmp, "H5Pcreate"), H5Pclose);
    check(H5Pset_fapl_mpio(fapl.get(), comm_, MPI_INFO_NULL), tmp, "H5Pset_fapl_mpio");
    Handle fileId(
        check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), tmp, "H5Fcreate"),
        H5Fclose);
    for (const CellField& f : fields) writeField(fileId.get(), f, grid_, local_, tmp);

    const std::int64_t step64 = step;
    const int nx = grid_.nx, ny = grid_.ny;
    const hid_t root = fileId.get();
    scalarAttribute(root, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step64, tmp);
    scalarAttribute(root, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time, tmp);
    scalarAttribute(root, "dx", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &grid_.dx, tmp);
    scalarAttribute(root, "nx", H5T_STD_I32LE, H5T_NATIVE_INT, &nx, tmp);
    scalarAttribute(root, "ny", H5T_STD_I32LE, H5T_NATIVE_INT, &ny, tmp);
    if (grid_.is3d()) scalarAttribute(root, "nz", H5T_STD_I32LE, H5T_NATIVE_INT, &grid_.nz, tmp);
    for (const auto& [key, value] : attributes) {
      scalarAttribute(root, key, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, tmp);
    }
    check(fileId.close(), tmp, "H5Fclose");
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  // The file is closed on every rank here; on failure the partial file is removed.
  int ok = error.empty() ? 1 : 0, allOk = 0;
  MPI_Allreduce(&ok, &allOk, 1, MPI_INT, MPI_LAND, comm_);
  if (!allOk) {
    if (rank == 0) {
      std::error_code ignore;
      fs::remove(tmp, ignore);
    }
    agree(comm_, error);
  }

  if (rank == 0) {
    try {
      commitFile(tmp, path);
    } catch (const WriteError& e) {
      error = e.what();
    }
  }
  agree(comm_, error);
  return path;
}

}  // namespace lbdem::io
