#pragma once
// The lattice part of a checkpoint: one HDF5 file written collectively with parallel HDF5,
// each array as a global [ny][nx][components] dataset in 2D, [nz][ny][nx][components] in 3D
// (GridGeometry::nz > 1), so that a run restarts on any number of ranks: each reads its new
// block's hyperslab (including a split along z). Named numbers and texts are root attributes.
// The file carries a format version ("format" = kCheckpointFormat) and its lattice size ("nx",
// "ny", and in 3D only "nz": a 2D file is exactly what it was before 3D existed, and the
// presence of "nz" marks a 3D file). A reader refuses another version, a 2D file for a 3D case
// or a 3D file for a 2D case, another lattice size, or a missing array, with a message naming
// the file. The names "format", "nx", "ny" and "nz" are reserved for these attributes.

#include <mpi.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "decomposition.h"
#include "field_output.h"

namespace lbdem::io {

inline constexpr int kCheckpointFormat = 1;

struct CheckpointContents {
  std::vector<CellField> arrays;  // local block, as for Hdf5Fields
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> texts;
};

// Collective: writes `path` (under a temporary name, renamed when complete).
void writeCheckpointFile(MPI_Comm comm, const std::filesystem::path& path, const GridGeometry& grid,
                         const lbm::Box& local, const CheckpointContents& contents);

// Collective: opens a checkpoint file and checks its format and lattice size; throws
// std::runtime_error naming the file and what is wrong.
class CheckpointReader {
 public:
  CheckpointReader(MPI_Comm comm, const std::filesystem::path& path, const GridGeometry& grid,
                   const lbm::Box& local);
  ~CheckpointReader();
  CheckpointReader(const CheckpointReader&) = delete;
  CheckpointReader& operator=(const CheckpointReader&) = delete;

  bool has(const std::string& name) const;  // a number or text of that name
  double number(const std::string& name) const;
  std::string text(const std::string& name) const;
  bool hasArray(const std::string& name) const;
  // Reads this rank's block of an array of `components` values per node.
  std::vector<double> array(const std::string& name, int components) const;
  // Reads one component of it into values[x + nx (y + ny z)] (one value per node of the block):
  // an array read a component at a time, with the checks of array(). Collective.
  void arrayComponent(const std::string& name, int components, int component, double* values) const;

 private:
  void checkHeader(const GridGeometry& grid);
  // array() (component < 0) or arrayComponent(): checks that the array exists with the
  // lattice's shape and `components`, then reads the block (collective).
  void readBlock(const std::string& name, int components, int component, double* values) const;

  MPI_Comm comm_;
  std::filesystem::path path_;
  GridGeometry grid_;
  lbm::Box local_;
  long file_ = -1;  // hid_t
};

}  // namespace lbdem::io
