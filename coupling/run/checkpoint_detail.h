#pragma once
// What the checkpoint files share (internal to coupling/run): the checkpoint format and grid,
// a folder's completeness and the checksums of its files and of state.json
// (checkpoint_integrity.cpp), the inputs recorded and compared on a restart (restart_inputs.cpp).

#include <mpi.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "case_config.h"
#include "checked_write.h"
#include "checkpoint.h"
#include "precision.h"

namespace lbdem::coupling::detail {

constexpr int kCheckpointFormat = io::kCheckpointFormat;

// The populations' array in lattice.h5 and its units, by the precision the run stores them in:
// f*_i in double ("populations"); in single precision the deviations f*_i - w_i the lattice
// stores as floats, written as doubles (exact), under a name of their own so that no reader
// takes them for populations. lattice.h5's text "precision" and state.json's "precision" say
// which ("double" where absent: every checkpoint written before single precision existed).
constexpr const char* kPrecisionKey = "precision";
inline const char* populationArray(lbm::Precision p) {
  return p == lbm::Precision::Single ? "population_deviations" : "populations";
}
inline const char* populationUnits(lbm::Precision p) {
  return p == lbm::Precision::Single ? "lattice units, f_i - w_i" : "lattice units";
}

inline io::GridGeometry gridOf(const CaseConfig& config) {
  io::GridGeometry g{config.domain.nx, config.domain.ny, config.domain.dx};
  g.nz = config.domain.nz;
  return g;
}

// checkpoint_integrity.cpp
// A folder with both state.json and lattice.h5.
bool complete(const std::filesystem::path& p);
// Whether checkpoint folder a was written before b: by the flow's step, then the phase (the flow
// at its step, then a tracer test's, then a leach's checkpoints), then the phase's step.
bool writtenBefore(const std::filesystem::path& a, const std::filesystem::path& b);
// {"bytes", "fnv1a64"} of a file's digest.
nlohmann::json digestJson(const io::FileDigest& d);
// state.json's checksum of its own contents: FNV-1a of the compact JSON of every other key.
constexpr const char* kStateChecksum = "state_fnv1a64";
std::string stateChecksum(const nlohmann::json& withoutIt);

// restart_inputs.cpp
// What the checkpoint records of the inputs (state.json "inputs").
nlohmann::json inputsOf(const CaseConfig& config);
// The inputs that define the state must be those the checkpoint recorded (collective); throws
// InputError naming the file or key that changed. Checkpoints without the record pass.
void checkInputs(const CaseConfig& config, const std::filesystem::path& checkpoint, MPI_Comm comm);

}  // namespace lbdem::coupling::detail
