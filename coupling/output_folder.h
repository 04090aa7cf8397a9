#pragma once
// The run folder: made or checked before a run starts, and files written into it whole.

#include <mpi.h>

#include <filesystem>
#include <string>

#include "case_config.h"

namespace lbdem::coupling {

// Makes outDir (collective). Refuses (InputError for --out) a folder that holds an earlier run
// (summary.json) unless overwriting, when the earlier run's outputs are removed; a restart that
// continues in its own run folder keeps them.
void prepareOutputFolder(const CaseConfig& config, const std::filesystem::path& outDir,
                         bool overwrite, const std::filesystem::path& restart, MPI_Comm comm);

// Writes text to path through a temporary file renamed into place; throws std::runtime_error.
void writeAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace lbdem::coupling
