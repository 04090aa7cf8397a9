#pragma once
// Writers of lattice fields for ParaView (VTK XML ImageData with a .pvd series) and for
// analysis (HDF5). Each rank passes the fields of its own block; the files describe the
// whole domain. Every file is written under a temporary name and renamed into place, so a
// killed run never leaves a truncated file that looks complete.
//
// Geometry: node (i, j) is the VTK *cell* [i dx, (i+1) dx] x [j dx, (j+1) dx], so the image's
// points run over [0, nx] x [0, ny] with spacing dx and origin (0, 0), and every field is
// CellData. Blocks of different ranks then tile the domain without overlap.
//
// 3D (GridGeometry::nz > 1): node (i, j, k) is the cell [i dx, (i+1) dx] x [j dx, (j+1) dx] x
// [k dx, (k+1) dx]; the image's points run over [0, nx] x [0, ny] x [0, nz], blocks may be split
// along z as well (Box::z0, Box::nz), and the HDF5 datasets gain a leading z axis:
// [nz][ny][nx] (scalars) or [nz][ny][nx][components]. A 2D grid (nz = 1) writes exactly the
// files it wrote before 3D existed.

#include <mpi.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "decomposition.h"

namespace lbdem::io {

// One field of the local block: data[c + components * (x + nx * (y + ny * z))] for component c
// of local node (x, y, z) (z = 0 in 2D), nx, ny the block's sizes. Units are written into the file
// (VTK: a one-value string array "<name>_units" in the FieldData; HDF5: a "units" attribute on the
// dataset).
struct CellField {
  std::string name;    // e.g. "velocity", "speed", "pressure", "density"
  int components = 1;  // 1 (scalar) or 3 (vector; 2D vectors are padded with z = 0 by the caller)
  const double* data = nullptr;
  std::string units;  // e.g. "m/s"
  // In place of data (null): fill(c, values) puts component c of every node of the block into
  // values[x + nx (y + ny z)], called once or more per component while the field is written (it
  // must give the same values each time), so that a large field (a checkpoint's populations) is
  // never held whole beside the lattice. The file is the one `data` would give.
  std::function<void(int component, double* values)> fill = {};
};

struct GridGeometry {
  int nx = 0, ny = 0;  // global lattice size
  double dx = 1.0;     // lattice spacing [m]
  int nz = 1;          // global lattice size along z; 1 means a 2D lattice
  bool is3d() const { return nz > 1; }
};

namespace detail {

// What both field writers hold: the communicator, the directory and file stem, the global grid
// and this rank's block of it, which must be non-empty and inside the grid
// (std::invalid_argument naming `writer` otherwise).
class BlockWriter {
 protected:
  BlockWriter(const char* writer, MPI_Comm comm, std::filesystem::path dir, std::string name,
              GridGeometry grid, lbm::Box local);

  MPI_Comm comm_;
  std::filesystem::path dir_;
  std::string name_;
  GridGeometry grid_;
  lbm::Box local_;
};

}  // namespace detail

// A time series of VTK ImageData files and the .pvd index that ParaView opens.
// Serial: DIR/NAME_<step>.vti. Under MPI (more than one rank): DIR/NAME_<step>.pvti with its
// pieces DIR/NAME_<step>/piece_<rank>.vti. DIR/NAME.pvd lists every step written so far and is
// rewritten (atomically) after each write.
class VtkSeries : private detail::BlockWriter {
 public:
  VtkSeries(MPI_Comm comm, std::filesystem::path dir, std::string name, GridGeometry grid,
            lbm::Box local);
  // Collective. Writes one time step; time in seconds.
  void write(long step, double time, const std::vector<CellField>& fields);
  std::filesystem::path pvdPath() const;
  // A restarted run: keeps the entries of the existing .pvd up to `time` [s], so that the
  // index goes on listing the steps written before the restart.
  void resume(double time);

 private:
  std::vector<std::pair<double, std::string>> entries_;  // (time, file relative to dir)
};

// Writes DIR/NAME_<step>.h5 with one dataset per field of shape [ny][nx] (scalars) or
// [ny][nx][components] in 2D, [nz][ny][nx] or [nz][ny][nx][components] in 3D, collectively
// with parallel HDF5 (each rank its hyperslab), and attributes: on each dataset "units"; on
// the root "step", "time" [s], "dx" [m], "nx", "ny", in 3D also "nz", and the given extra
// scalar attributes.
class Hdf5Fields : private detail::BlockWriter {
 public:
  Hdf5Fields(MPI_Comm comm, std::filesystem::path dir, std::string name, GridGeometry grid,
             lbm::Box local);
  // Collective. Returns the path written.
  std::filesystem::path write(long step, double time, const std::vector<CellField>& fields,
                              const std::map<std::string, double>& attributes = {});
};

}  // namespace lbdem::io
