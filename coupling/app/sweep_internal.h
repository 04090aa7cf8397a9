#pragma once
// What the parts of lbdem sweep share (sweep.cpp, sweep_local.cpp, sweep_slurm.cpp,
// sweep_table.cpp): the marks the scripts write into a case's log, words for bash, folders,
// command.sh, a case's exit status and sweep.csv.

#include <filesystem>
#include <string>
#include <vector>

#include "sweep.h"

namespace lbdem::coupling::detail {

// The line command.sh writes into a case's log before each run it makes (a --restart appends
// to the log of the runs before it), and the lines of an emitted sweep.slurm: before each run
// of its task, and when a sweep is emitted with --overwrite over a case folder that holds a log
// (the runs above it are an earlier sweep's).
inline constexpr const char* kAttemptMark = "command.sh: running";
inline constexpr const char* kTaskMark = "sweep.slurm: running";
inline constexpr const char* kEmittedMark = "sweep.slurm: emitted";

// A case name as one line of a message: control characters escaped, a long one cut.
std::string shownName(const std::string& name);

// A word for bash: as it is when it holds only characters bash takes literally, else in single
// quotes.
std::string shellWord(const std::string& text);
std::string shellWords(const std::vector<std::string>& words);

// Creates the folder and its parents; throws io::WriteError when it cannot.
void makeFolder(const std::filesystem::path& dir);

// An absolute, normal path without a trailing separator.
std::filesystem::path absolutePath(const std::string& path);

// DIR/command.sh: the case's command line, to be run by hand as its sweep runs it, with the
// options given to it added (--restart DIR).
void writeCommandScript(const std::filesystem::path& dir, const std::string& about,
                        const std::string& line);

// A command line as one line of a comment: its words for bash, line breaks and other control
// characters escaped.
std::string commentLine(const std::vector<std::string>& words);

// A case stopped by SIGINT or SIGTERM after its checkpoint (lbdem's 130 and 143).
bool interrupted(int status);

// What a case's folder says of its run: its exit status, or -1 when it has none.
int readExitStatus(const std::filesystem::path& dir);

// outDir/sweep.csv: one row per case; returns how many failed or have not finished.
int writeTable(const Sweep& sweep, const std::filesystem::path& outDir,
               const std::vector<int>& status);

}  // namespace lbdem::coupling::detail
