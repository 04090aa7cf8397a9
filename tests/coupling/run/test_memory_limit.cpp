// The memory a process may use (coupling/run/memory_estimate.h): the limits of the cgroups that
// hold it, read from fake /proc and /sys/fs/cgroup trees laid out as the kernel lays them out
// (cgroup v2, v1 beside a v2 hierarchy without the memory controller, a container's namespace), and
// the spacing the memory refusal suggests: one the case takes, and the finest such that fits.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <string>
#include <utility>

#include "case_config.h"
#include "memory_estimate.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
constexpr double kMiB = 1024.0 * 1024.0;
// cgroup v1's "no limit" on x86-64: the page counter's maximum in bytes.
const char* kV1Unlimited = "9223372036854771712";

// A fresh folder with proc/ and cgroup/ under it, removed at the end of the test.
class FakeRoots : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("lbdem_memory_limit_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(proc() / "self");
    fs::create_directories(cgroup());
    // The machine's: 24 GB available, this process 50 MiB resident.
    write(proc() / "meminfo", "MemTotal:       25000000 kB\nMemAvailable:   24000000 kB\n");
    write(proc() / "self" / "status", "Name:\tlbdem\nVmRSS:\t   51200 kB\nThreads:\t1\n");
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path proc() const { return root_ / "proc"; }
  fs::path cgroup() const { return root_ / "cgroup"; }

  static void write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }
  // A v2 cgroup folder with its memory files ("max" where a limit is not set).
  static void v2Group(const fs::path& dir, const std::string& max,
                      const std::string& high = "max") {
    write(dir / "memory.max", max + "\n");
    write(dir / "memory.high", high + "\n");
  }
  static void v1Group(const fs::path& dir, const std::string& limit, bool hierarchy = true) {
    write(dir / "memory.limit_in_bytes", limit + "\n");
    write(dir / "memory.use_hierarchy", hierarchy ? "1\n" : "0\n");
  }

  MemoryLimit read() const {
    const std::optional<MemoryLimit> limit = availableMemory(proc(), cgroup());
    EXPECT_TRUE(limit.has_value());
    return limit.value_or(MemoryLimit{});
  }

  fs::path root_;
};

// A Slurm job under cgroup v2: the job's 1 GiB limit two levels above the task's cgroup.
TEST_F(FakeRoots, V2TheTightestAncestorLimits) {
  write(proc() / "self" / "cgroup", "0::/system.slice/slurmstepd.scope/job_12/step_0/task_0\n");
  write(cgroup() / "cgroup.controllers", "cpuset cpu io memory pids\n");
  const fs::path job = cgroup() / "system.slice" / "slurmstepd.scope" / "job_12";
  v2Group(cgroup() / "system.slice", "max");
  v2Group(cgroup() / "system.slice" / "slurmstepd.scope", "max");
  v2Group(job, "1073741824");
  v2Group(job / "step_0", "max");
  v2Group(job / "step_0" / "task_0", "max");
  const MemoryLimit limit = read();
  EXPECT_DOUBLE_EQ(limit.bytes, kGiB);
  EXPECT_EQ(limit.source, "memory.max of the cgroup " + job.string());
}

// memory.high below memory.max, on the process's own cgroup, is the tighter.
TEST_F(FakeRoots, V2MemoryHighCounts) {
  write(proc() / "self" / "cgroup", "0::/job/task\n");
  write(cgroup() / "cgroup.controllers", "memory\n");
  v2Group(cgroup() / "job", "2147483648");
  v2Group(cgroup() / "job" / "task", "max", "1610612736");
  const MemoryLimit limit = read();
  EXPECT_DOUBLE_EQ(limit.bytes, 1.5 * kGiB);
  EXPECT_NE(limit.source.find("memory.high of the cgroup " + (cgroup() / "job" / "task").string()),
            std::string::npos)
      << limit.source;
}

// What the cgroup already holds counts against its limit, less the page cache (the kernel
// reclaims it; shared memory stays) and less this process's own resident set.
TEST_F(FakeRoots, V2UsageOfOthersIsSubtracted) {
  write(proc() / "self" / "cgroup", "0::/job\n");
  write(cgroup() / "cgroup.controllers", "memory\n");
  v2Group(cgroup() / "job", "1073741824");
  write(cgroup() / "job" / "memory.current", std::to_string(long(400 * kMiB)) + "\n");
  write(cgroup() / "job" / "memory.stat", "anon 100000\nfile " + std::to_string(long(250 * kMiB)) +
                                              "\nshmem " + std::to_string(long(20 * kMiB)) + "\n");
  // 400 MiB - 250 MiB of cache + 20 MiB of it shared memory - 50 MiB of this process: 120 MiB.
  const MemoryLimit limit = read();
  EXPECT_DOUBLE_EQ(limit.bytes, kGiB - 120 * kMiB);
  EXPECT_EQ(limit.source, "memory.max of the cgroup " + (cgroup() / "job").string() +
                              " (1.07 GB, 126 MB of it already in use)");
}

// cgroup v1 (the memory controller's own hierarchy beside a v2 one that lacks it): the job's
// memory.limit_in_bytes; unlimited levels and the v2 hierarchy leave it.
TEST_F(FakeRoots, V1TheTightestAncestorLimits) {
  write(proc() / "self" / "cgroup",
        "9:name=systemd:/\n5:cpu,cpuacct:/\n4:memory:/slurm/uid_0/job_5/step_batch\n0::/\n");
  write(cgroup() / "unified" / "cgroup.controllers", "hugetlb\n");
  const fs::path memory = cgroup() / "memory";
  v1Group(memory, kV1Unlimited);
  v1Group(memory / "slurm", kV1Unlimited);
  v1Group(memory / "slurm" / "uid_0", "8589934592");
  v1Group(memory / "slurm" / "uid_0" / "job_5", "2147483648");
  v1Group(memory / "slurm" / "uid_0" / "job_5" / "step_batch", kV1Unlimited);
  const MemoryLimit limit = read();
  EXPECT_DOUBLE_EQ(limit.bytes, 2 * kGiB);
  EXPECT_NE(limit.source.find("memory.limit_in_bytes of the cgroup " +
                              (memory / "slurm" / "uid_0" / "job_5").string()),
            std::string::npos)
      << limit.source;
}

// v1: an ancestor that does not count its children (memory.use_hierarchy = 0) does not limit
// them; the usage figures of v1 (usage_in_bytes, total_cache) count as v2's do.
TEST_F(FakeRoots, V1WithoutHierarchyAndWithUsage) {
  write(proc() / "self" / "cgroup", "4:memory:/outer/inner\n");
  const fs::path memory = cgroup() / "memory";
  v1Group(memory, kV1Unlimited);
  v1Group(memory / "outer", "536870912", false);
  v1Group(memory / "outer" / "inner", "3221225472");
  write(memory / "outer" / "inner" / "memory.usage_in_bytes",
        std::to_string(long(300 * kMiB)) + "\n");
  write(memory / "outer" / "inner" / "memory.stat",
        "cache 1\nrss 2\ntotal_cache " + std::to_string(long(50 * kMiB)) + "\ntotal_shmem 0\n");
  // 3 GiB less 300 - 50 - 50 MiB.
  EXPECT_DOUBLE_EQ(read().bytes, 3 * kGiB - 200 * kMiB);
}

// A container's cgroup namespace: the mount shows the container's own cgroup at its root, where
// /proc/self/cgroup says "/" (or a path the mount does not hold): the root's limit.
TEST_F(FakeRoots, ContainerNamespaceRoot) {
  write(proc() / "self" / "cgroup", "0::/\n");
  write(cgroup() / "cgroup.controllers", "memory\n");
  v2Group(cgroup(), "4294967296");
  EXPECT_DOUBLE_EQ(read().bytes, 4 * kGiB);
  write(proc() / "self" / "cgroup", "0::/kubepods/pod7/ctr/app\n");
  v2Group(cgroup() / "app", "3221225472");
  EXPECT_DOUBLE_EQ(read().bytes, 3 * kGiB);  // the tail found under the mount, then the root
}

// Without cgroup limits (or below them), MemAvailable is the figure.
TEST_F(FakeRoots, MemAvailableWhenTighter) {
  write(proc() / "self" / "cgroup", "0::/job\n");
  write(cgroup() / "cgroup.controllers", "memory\n");
  v2Group(cgroup() / "job", "107374182400");  // 100 GiB
  const MemoryLimit limit = read();
  EXPECT_DOUBLE_EQ(limit.bytes, 24000000.0 * 1024);
  EXPECT_NE(limit.source.find("MemAvailable of " + (proc() / "meminfo").string()),
            std::string::npos)
      << limit.source;
}

TEST_F(FakeRoots, NothingReadable) {
  fs::remove(proc() / "meminfo");
  EXPECT_FALSE(availableMemory(proc(), cgroup()).has_value());
  write(cgroup() / "cgroup.controllers", "memory\n");
  v2Group(cgroup(), "garbage");  // neither a count of bytes nor "max": no limit read
  EXPECT_FALSE(availableMemory(proc(), cgroup()).has_value());
}

// The estimate of a single rank's lattice, as estimateMemory makes it, with `available` bytes.
MemoryEstimate singleRank(const CaseConfig& c, double available) {
  MemoryEstimate e;
  e.bytesPerNode = bytesPerNode(c, c.run.coarseLevels.value_or(0), 1);
  e.block = {c.domain.nx, c.domain.ny, c.domain.nz};
  e.nodesPerRank =
      double(c.domain.nx + 2) * (c.domain.ny + 2) * (c.domain.threeD() ? c.domain.nz + 2 : 1);
  e.perRank = e.total = e.bytesPerNode * e.nodesPerRank + 100.0 * kMiB;
  e.available = available;
  e.availableSource = "memory.max of the cgroup /test";
  return e;
}

// The spacing the refusal names, parsed from its message ("" when it names none).
std::string suggestedDx(const CaseConfig& c, double available) {
  try {
    checkMemory(c, singleRank(c, available));
    ADD_FAILURE() << "not refused";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), "domain.dx");
    EXPECT_NE(what.find("memory.max of the cgroup /test"), std::string::npos) << what;
    std::smatch m;
    if (std::regex_search(what, m,
                          std::regex("increase domain\\.dx \\(domain\\.dx = ([0-9.e+-]+) m (with "
                                     "run\\.coarse_levels = [0-9] )?would fit: ")))
      return m[1];
    ADD_FAILURE() << "no spacing suggested: " << what;
  }
  return "";
}

// The suggested spacing is taken by the case, fits, and no spacing between the case's and it
// that the case takes fits (the finest).
void expectFinestValid(const std::string& text, double available) {
  const CaseConfig c = parseCase(text, "case.toml");
  const std::string dx = suggestedDx(c, available);
  ASSERT_FALSE(dx.empty());
  CaseConfig coarser;
  ASSERT_NO_THROW(coarser = parseCase(text, "case.toml", {"domain.dx=" + dx})) << dx;
  EXPECT_NO_THROW(checkMemory(coarser, singleRank(coarser, available))) << dx;
  // Every spacing p/q times the case's that divides the domain (p divides every node count)
  // and lies between the two is refused for memory.
  long common = std::gcd(c.domain.nx, c.domain.ny);
  if (c.domain.threeD()) common = std::gcd(common, long(c.domain.nz));
  const double ratio = std::stod(dx) / c.domain.dx;
  for (long p = 2; p <= common; ++p) {
    if (common % p != 0) continue;
    for (long q = 1; q < p; ++q) {
      const double r = double(p) / double(q);
      if (r >= ratio * (1 - 1e-9)) continue;
      CaseConfig finer = c;
      finer.domain.dx = c.domain.dx * r;
      try {
        validate(finer);
      } catch (const InputError&) {
        continue;
      }
      EXPECT_THROW(checkMemory(finer, singleRank(finer, available)), InputError)
          << "dx = " << finer.domain.dx << " fits, finer than " << dx;
    }
  }
}

// 60 x 180 nodes of 1 mm: a third of the memory needed. The spacing that would just fit,
// sqrt(3) mm, is no whole divisor of 60 mm; the refusal names one that is.
TEST(MemoryRefusal, SuggestsAFittingSpacingThatDividesTheDomain2D) {
  const std::string text =
      "[domain]\ndx = 1e-3\nwidth = 0.06\nheight = 0.18\n[fluid]\nnu = 1e-6\ntau = 0.8\n";
  const CaseConfig c = parseCase(text, "case.toml");
  const double needed = singleRank(c, 0).total;
  const double available = 100.0 * kMiB + (needed - 100.0 * kMiB) / 3.0;
  expectFinestValid(text, available);
  const std::string dx = suggestedDx(c, available);
  const double nx = 0.06 / std::stod(dx), ny = 0.18 / std::stod(dx);
  // Whole numbers of nodes as lbdem reads them (within 1e-6 of one).
  EXPECT_NEAR(nx, std::round(nx), 1e-6 * nx) << dx;
  EXPECT_NEAR(ny, std::round(ny), 1e-6 * ny) << dx;
}

// A 3D column (a wall of 30 nodes across, 40 x 40 x 100 nodes): a fifth of the memory needed.
TEST(MemoryRefusal, SuggestsAFittingSpacingThatDividesTheDomain3D) {
  const std::string text =
      "[domain]\ndimension = 3\ndx = 1e-3\nwidth = 0.04\nheight = 0.04\ndepth = 0.1\n"
      "cylinder_diameter = 0.03\n[fluid]\nnu = 1e-6\ntau = 0.8\n";
  const CaseConfig c = parseCase(text, "case.toml");
  const double needed = singleRank(c, 0).total;
  expectFinestValid(text, 100.0 * kMiB + (needed - 100.0 * kMiB) / 5.0);
}

// Single-precision populations take half the lattice's bytes per node (72 -> 36 in 2D, 152 -> 76
// in 3D); every other entry (the steady check, the bed, the output) stays.
TEST(MemoryEstimate, SinglePrecisionHalvesTheLattice) {
  const std::string box2 =
      "[domain]\ndx = 1e-3\nwidth = 0.06\nheight = 0.18\n[fluid]\nnu = 1e-6\ntau = 0.8\n";
  const std::string box3 =
      "[domain]\ndimension = 3\ndx = 1e-3\nwidth = 0.04\nheight = 0.04\ndepth = 0.1\n"
      "cylinder_diameter = 0.03\n[fluid]\nnu = 1e-6\ntau = 0.8\n";
  for (const auto& [text, lattice] : {std::pair{box2, 72.0}, std::pair{box3, 152.0}}) {
    const CaseConfig d = parseCase(text, "case.toml");
    const CaseConfig s = parseCase(text, "case.toml", {"fluid.precision=single"});
    ASSERT_EQ(s.fluid.precision, lbdem::lbm::Precision::Single);
    EXPECT_DOUBLE_EQ(bytesPerNode(d, 0, 1) - bytesPerNode(s, 0, 1), lattice / 2.0) << text;
  }
}

// No coarser spacing divides 61 x 60 nodes: the refusal says so instead of naming one.
TEST(MemoryRefusal, NoDivisorNoSuggestion) {
  const CaseConfig c = parseCase(
      "[domain]\ndx = 1e-3\nwidth = 0.061\nheight = 0.06\n[fluid]\nnu = 1e-6\ntau = 0.8\n",
      "case.toml");
  const MemoryEstimate e = singleRank(c, 100.0 * kMiB + 1000.0);
  try {
    checkMemory(c, e);
    ADD_FAILURE() << "not refused";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("no coarser domain.dx that divides the domain into whole nodes fits"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
