// The checked write mechanism of every output (lbm/io/checked_write.h) and the ranks'
// agreement on a failed write (lbm/io/collective.h).
#include <gtest/gtest.h>
#include <mpi.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "checked_write.h"
#include "collective.h"

namespace {

namespace fs = std::filesystem;
using lbdem::io::WriteError;

int worldRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

struct ScratchDir {
  fs::path path;
  ScratchDir() {
    path = fs::temp_directory_path() / ("lbdem_checked_write_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ignore;
    fs::remove_all(path, ignore);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CheckedWrite, WritesTheWholeTextAndLeavesNoTemporaryFile) {
  ScratchDir scratch;
  const fs::path p = scratch.path / "summary.json";
  const std::string text(300000, 'x');
  lbdem::io::writeFileAtomic(p, text);
  EXPECT_EQ(slurp(p), text);
  EXPECT_FALSE(fs::exists(scratch.path / "summary.json.tmp"));
  lbdem::io::writeFileAtomic(p, "short\n");  // replaces, not appends
  EXPECT_EQ(slurp(p), "short\n");
}

TEST(CheckedWrite, AFailureNamesThePathAndTheSystemsReason) {
  ScratchDir scratch;
  const fs::path p = scratch.path / "missing" / "fields.pvd";
  std::string message;
  try {
    lbdem::io::writeFileAtomic(p, "text");
  } catch (const WriteError& e) {
    message = e.what();
  }
  EXPECT_EQ(message, p.string() + ": No such file or directory");
  EXPECT_EQ(lbdem::io::writeFailure(p, ENOSPC), p.string() + ": No space left on device");
}

TEST(CheckedWrite, CommitRemovesTheTemporaryFileWhenTheRenameFails) {
  ScratchDir scratch;
  const fs::path tmp = scratch.path / "piece.vti.tmp";
  std::ofstream(tmp) << "data";
  fs::create_directories(scratch.path / "piece.vti" / "not_empty");  // rename onto it fails
  EXPECT_THROW(lbdem::io::commitFile(tmp, scratch.path / "piece.vti"), WriteError);
  EXPECT_FALSE(fs::exists(tmp));
}

TEST(CheckedWrite, DigestIsFnv1aOfTheBytes) {
  ScratchDir scratch;
  const fs::path p = scratch.path / "a.txt";
  lbdem::io::writeFileAtomic(p, "a");
  const lbdem::io::FileDigest d = lbdem::io::digestFile(p);
  EXPECT_EQ(d.bytes, 1u);
  EXPECT_EQ(lbdem::io::hex64(d.fnv1a), "af63dc4c8601ec8c");  // FNV-1a 64 of "a" (reference)
  EXPECT_EQ(lbdem::io::fnv1a("a"), d.fnv1a);
}

// A failure on one rank reaches every rank with that rank's message (rank 0 prints it).
TEST(Agree, EveryRankThrowsTheFailingRanksMessage) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int failing = size - 1;
  const std::string mine =
      worldRank() == failing ? "out/fields_1.vti: No space left on device" : "";
  std::string message;
  try {
    lbdem::io::detail::agree(MPI_COMM_WORLD, mine, "test");
  } catch (const WriteError& e) {
    message = e.what();
  }
  EXPECT_EQ(message, "out/fields_1.vti: No space left on device");
  EXPECT_NO_THROW(lbdem::io::detail::agree(MPI_COMM_WORLD, "", "test"));
}

}  // namespace
