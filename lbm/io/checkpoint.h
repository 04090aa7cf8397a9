#pragma once
// The lattice part of a checkpoint: one HDF5 file written collectively with parallel HDF5,
// each array as a global [ny][nx][components] dataset (so that a run restarts on any number
// of ranks: each reads its new block's hyperslab), plus named numbers and texts as root
// attributes. The file carries a format version; a reader refuses another version or a
// missing array with a message naming the file.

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

 private:
  MPI_Comm comm_;
  std::filesystem::path path_;
  GridGeometry grid_;
  lbm::Box local_;
  long file_ = -1;  // hid_t
};

}  // namespace lbdem::io
