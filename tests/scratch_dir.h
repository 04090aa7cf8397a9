#pragma once
// A fresh scratch folder for a test, shared by all ranks of MPI_COMM_WORLD (named with rank
// 0's process id; rank 0 empties and creates it). Collective over MPI_COMM_WORLD.
#include <mpi.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

inline std::filesystem::path scratchDir(const std::string& name) {
  long id = ::getpid();
  MPI_Bcast(&id, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("lbdem_test_" + name + "_" + std::to_string(id));
  if (rank == 0) {
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return p;
}

// The same folder for the length of a scope: made on construction, removed (by rank 0, after every
// rank is done with it) on destruction. Collective over MPI_COMM_WORLD.
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& name = "scratch") : path(scratchDir(name)) {}
  ~ScratchDir() {
    MPI_Barrier(MPI_COMM_WORLD);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) {
      std::error_code ignore;
      std::filesystem::remove_all(path, ignore);
    }
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};
