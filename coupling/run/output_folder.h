#pragma once
// The run folder: made or checked before a run starts, and files written into it whole.

#include <mpi.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "case_config.h"

namespace lbdem::coupling {

// The run folder's list of what lbdem wrote there (OUT/MANIFEST): one path a line, relative
// to OUT, '#' comments allowed; postprocess/report appends its own files to it.
inline constexpr const char* kManifest = "MANIFEST";

// The most bytes of the names lbdem writes under a run folder ("checkpoint_00001000_tracer_
// 00001000/populations.h5.tmp" and shorter): what outputPathProblem adds to the folder's path.
inline constexpr std::size_t kLongestNameInRunFolder = 64;

// Why `path` cannot name an output on this system, or empty when it can: a component (a folder
// or file name) longer than NAME_MAX of the file system it would be on (pathconf of its nearest
// existing folder; 255 where unknown), the last one with `lastSuffix` more bytes (".tmp", 4, for
// a file written through a temporary), or the absolute path with `inside` more bytes (the names
// written under a folder) longer than PATH_MAX. Such a path fails only when the first file is
// written; it is refused before anything runs ("--out" in the callers' messages).
std::string outputPathProblem(const std::filesystem::path& path, std::size_t lastSuffix,
                              std::size_t inside);

// Makes outDir (collective). Refuses (InputError for --out) a path outputPathProblem refuses, a
// folder that holds an earlier run
// (summary.json) unless overwriting, when exactly the entries of its MANIFEST are removed (a
// folder of an older lbdem without one: fields*, particles*, checkpoint_*, summary.json, with
// a warning); a restart that continues in its own run folder keeps them. Refuses a folder it
// cannot write in (a probe file made and removed). Then keeps OUT/MANIFEST (root): every
// output written through io::writeFileAtomic / io::commitFile under outDir joins it.
void prepareOutputFolder(const CaseConfig& config, const std::filesystem::path& outDir,
                         bool overwrite, const std::filesystem::path& restart, MPI_Comm comm);

// The entries of outDir/MANIFEST (safe relative paths only; none if there is no manifest).
std::vector<std::string> readManifest(const std::filesystem::path& outDir);

// Adds a path under the run folder written by other means (a checkpoint folder renamed into
// place) to its MANIFEST.
void recordOutput(const std::filesystem::path& path);

// Writes text to path through a temporary file, flushed to the disk and renamed into place
// (io::writeFileAtomic); throws io::WriteError "PATH: the system's reason".
void writeAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace lbdem::coupling
