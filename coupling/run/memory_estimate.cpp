#include "memory_estimate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mpi_text.h"

namespace lbdem::coupling {

namespace {

// Bytes per node (halo included) of what a run holds, by phase; the run's peak is its largest
// phase. Each figure is what the structures hold (docs/performance.md#memory), checked against
// peak resident sets measured with /usr/bin/time -v (the table there).
struct NodeBytes {
  double lattice;  // one copy of the populations, double (AA pattern: lattice.h); half in single
  double steady;   // the steady check: the last checked velocity, the half-way field's change
  double bed;      // the solid field (cells, entries, footprints) and the update's line lists
  // The solute lattice (advection_diffusion.h): one copy of its populations (double; half in
  // single, which the tracer follows), the velocity (single), the solver's and the driver's solid
  // flags and the line list; at its start the flow's velocity in double beside them (the largest
  // of its phases).
  double tracer;
  double solutePopulations;  // the part of `tracer` that single precision halves
};
constexpr NodeBytes k2D{72.0, 16.0 + 8.0, 48.0, 40.0 + 8.0 + 2.0 + 3.0 + 16.0, 40.0};
constexpr NodeBytes k3D{152.0, 24.0 + 12.0, 72.0, 56.0 + 12.0 + 2.0 + 3.0 + 24.0, 56.0};
// An output's transient: the VTK piece holds every field at once (velocity, speed, pressure,
// density, solid fraction: 7 doubles); the HDF5 writer and a checkpoint fill a part of the rows at
// a time (two values per node).
constexpr double kVtkOutputBytes = 56.0;
// The leach's carrier fit (leach/conserving_carrier.h), on rank 0 over the whole lattice while
// both solute lattices are allocated: the gathered solid flags and velocity (doubles), the mask,
// the fluid nodes and their neighbours (longs), the five conjugate-gradient vectors and the
// correction, per node of the whole lattice.
constexpr double kCarrierBytes2D = 8.0 + 16.0 + 1.0 + 8.0 + 32.0 + 40.0 + 16.0;
constexpr double kCarrierBytes3D = 8.0 + 24.0 + 1.0 + 8.0 + 48.0 + 40.0 + 24.0;
constexpr double kPartWriteBytes = 16.0;
constexpr double kParticleBytes = 1024.0;  // a particle, its load, DEM and exchange copies
// MPI, HDF5, VTK, ITK, LIGGGHTS: the resident set of `lbdem check` is 80 MB, and a run's
// LIGGGHTS instance, threads and heap add about 10 MB.
constexpr double kLibraryBytes = 90.0 * 1024 * 1024;

namespace fs = std::filesystem;

// The first word of a file; none when it cannot be read.
std::optional<std::string> firstWord(const fs::path& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word)) return std::nullopt;
  return word;
}

// A count of bytes written in decimal digits; none for "max", an unreadable file or other text.
std::optional<double> readBytes(const fs::path& path) {
  const std::optional<std::string> word = firstWord(path);
  if (!word || word->empty() || word->size() > 20 ||
      word->find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stod(*word);
}

// The value of `key` in a file of "key value" lines (memory.stat, /proc/meminfo with the colon
// in the key, /proc/self/status); none when the file or the key is missing.
std::optional<double> keyedValue(const fs::path& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string k;
    double v = 0;
    if (s >> k && k == key && s >> v && v >= 0) return v;
  }
  return std::nullopt;
}

// The directories of a cgroup hierarchy mounted at `mount` that hold the process whose path in
// that hierarchy is `path` (a line of /proc/self/cgroup): its own first, then each parent up to
// the mount. A mount that shows a deeper part of the hierarchy than the path starts from (a
// container's cgroup namespace) holds the longest tail of the path that is there; the mount
// itself when no part of it is.
std::vector<fs::path> cgroupChain(const fs::path& mount, const std::string& path) {
  std::vector<std::string> parts;
  for (const auto& part : fs::path(path).lexically_normal()) {
    const std::string p = part.string();
    if (!p.empty() && p != "/" && p != "." && p != "..") parts.push_back(p);
  }
  std::error_code ec;
  for (std::size_t skip = 0; skip <= parts.size(); ++skip) {
    fs::path dir = mount;
    for (std::size_t k = skip; k < parts.size(); ++k) dir /= parts[k];
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> chain{dir};
    for (std::size_t k = skip; k < parts.size(); ++k) chain.push_back(chain.back().parent_path());
    return chain;
  }
  return {mount};
}

// The tighter of two limits.
void tighten(std::optional<MemoryLimit>& best, double bytes, const std::string& source) {
  if (!best || bytes < best->bytes) best = MemoryLimit{std::max(0.0, bytes), source};
}

// What a cgroup's memory holds that the process's run cannot use: its usage less the page
// cache, which the kernel reclaims (tmpfs and shared memory stay), and less this process's own
// resident set, which the estimate counts (its libraries); 0 when the figures are missing.
double usedByOthers(const fs::path& usage, const fs::path& stat, const char* cacheKey,
                    const char* shmemKey, double ownResident) {
  const std::optional<double> current = readBytes(usage);
  const std::optional<double> cache = keyedValue(stat, cacheKey);
  if (!current || !cache) return 0.0;
  const double shmem = keyedValue(stat, shmemKey).value_or(0.0);
  return std::max(0.0, *current - *cache + shmem - ownResident);
}

// "memory.max of the cgroup DIR", and "(1.07 GB, 3.2 MB of it already in use)" where some is.
std::string limitSource(const char* file, const fs::path& dir, double limit, double used) {
  return fmt::format("{} of the cgroup {}{}", file, dir.string(),
                     used > 0 ? fmt::format(" ({}, {} of it already in use)", formatBytes(limit),
                                            formatBytes(used))
                              : std::string());
}

// cgroup v2: memory.max (the kernel's OOM kill above it) and memory.high (throttled and
// reclaimed hard above it: a run there crawls) of each cgroup of the chain.
void cgroupV2Limits(const std::vector<fs::path>& chain, double ownResident,
                    std::optional<MemoryLimit>& best) {
  for (const fs::path& dir : chain) {
    for (const char* file : {"memory.max", "memory.high"}) {
      const std::optional<double> limit = readBytes(dir / file);
      if (!limit) continue;
      const double used =
          usedByOthers(dir / "memory.current", dir / "memory.stat", "file", "shmem", ownResident);
      tighten(best, *limit - used, limitSource(file, dir, *limit, used));
    }
  }
}

// cgroup v1: memory.limit_in_bytes of each cgroup of the chain; an ancestor whose
// memory.use_hierarchy is 0 does not count its children's memory and so does not limit them.
void cgroupV1Limits(const std::vector<fs::path>& chain, double ownResident,
                    std::optional<MemoryLimit>& best) {
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const fs::path& dir = chain[k];
    if (k > 0 && firstWord(dir / "memory.use_hierarchy").value_or("1") == "0") continue;
    const std::optional<double> limit = readBytes(dir / "memory.limit_in_bytes");
    if (!limit || *limit >= 0x1p62) continue;  // no limit: the page counter's maximum
    const fs::path stat = dir / "memory.stat";
    const bool hierarchical = keyedValue(stat, "total_cache").has_value();
    const double used =
        usedByOthers(dir / "memory.usage_in_bytes", stat, hierarchical ? "total_cache" : "cache",
                     hierarchical ? "total_shmem" : "shmem", ownResident);
    tighten(best, *limit - used, limitSource("memory.limit_in_bytes", dir, *limit, used));
  }
}

// Whether a comma-separated list of controllers (a line of /proc/self/cgroup, a v1 mount's
// folder name) names the memory controller.
bool namesMemory(const std::string& list) {
  std::istringstream s(list);
  for (std::string c; std::getline(s, c, ',');)
    if (c == "memory") return true;
  return false;
}

// The smallest domain.dx, coarser than the case's, that the case takes (the domain's lengths
// whole multiples of it, the case valid with it) and whose estimate fits in the memory
// available: its text, the case with it, and its estimate; none when there is no such dx.
struct Coarser {
  std::string dx;
  std::string size;
  double total = 0;
};

std::optional<Coarser> finestFittingDx(const CaseConfig& c, const MemoryEstimate& e) {
  const int dimension = c.domain.threeD() ? 3 : 2;
  const long n[3] = {c.domain.nx, c.domain.ny, c.domain.threeD() ? c.domain.nz : 1};
  const double lattice = e.bytesPerNode * e.nodesPerRank * e.ranks;
  const double fixed = std::max(0.0, e.total - lattice);  // particles and libraries
  const double room = *e.available - fixed;
  if (!(room > 0)) return std::nullopt;
  // A spacing p / q times the case's (p, q whole) divides every length exactly when p divides
  // every node count; the nodes scale as (q / p)^dimension.
  const double least = std::pow(lattice / room, 1.0 / dimension);
  long common = n[0];
  for (int a = 1; a < dimension; ++a) common = std::gcd(common, n[a]);
  std::vector<std::pair<long, long>> ratios;  // (p, q), coarser than the case's and above least
  for (long d = 1; d * d <= common; ++d) {
    if (common % d != 0) continue;
    for (const long p : {d, common / d}) {
      const long most = long(std::floor(double(p) / least));
      for (long q = std::min(most, p - 1); q >= 1 && q > most - 4; --q) {
        if (std::gcd(p, q) == 1) ratios.emplace_back(p, q);
      }
    }
  }
  std::sort(ratios.begin(), ratios.end(),
            [](const auto& a, const auto& b) { return a.first * b.second < b.first * a.second; });
  ratios.erase(std::unique(ratios.begin(), ratios.end()), ratios.end());
  if (ratios.size() > 64) ratios.resize(64);
  // The coarse start a case leaving run.coarse_levels out gets (validateCoarseStart): the case's
  // own levels may be that choice, made afresh at another spacing.
  auto automaticLevels = [](const CaseConfig& k) {
    int levels = 0;
    if (k.irrigation.rate) {
      while (levels < kAutomaticCoarseLevels && coarseStartObstacle(k, levels + 1).empty())
        ++levels;
    }
    return levels;
  };
  const bool maybeAutomatic = c.run.coarseLevels.value_or(0) == automaticLevels(c);
  // The case at the spacing written as `text`, validated; none when it refuses it or when the
  // text rounds it off the node counts p / q times the case's.
  auto atSpacing = [&](const std::string& text, long p, long q,
                       bool chooseLevels) -> std::optional<CaseConfig> {
    CaseConfig k = c;
    k.domain.dx = std::stod(text);
    if (chooseLevels) k.run.coarseLevels.reset();
    try {
      validate(k);
    } catch (const InputError&) {
      return std::nullopt;
    }
    if (long(k.domain.nx) * p != n[0] * q || long(k.domain.ny) * p != n[1] * q ||
        (dimension == 3 && long(k.domain.nz) * p != n[2] * q))
      return std::nullopt;
    return k;
  };
  for (const auto& [p, q] : ratios) {
    const double dx = c.domain.dx * double(p) / double(q);
    std::optional<CaseConfig> coarser;
    std::string text;
    bool chosen = false;  // run.coarse_levels chosen afresh
    // The shortest text that gives a spacing the case takes.
    for (const char* form : {"{:.4g}", "{:.6g}", "{:.10g}", "{:.17g}"}) {
      text = fmt::format(fmt::runtime(form), dx);
      coarser = atSpacing(text, p, q, false);
      if (!coarser && maybeAutomatic && c.run.coarseLevels.value_or(0) > 0) {
        coarser = atSpacing(text, p, q, true);
        chosen = coarser.has_value();
      }
      if (coarser) break;
    }
    if (!coarser) continue;
    // A case that chooses its coarse start (run.coarse_levels left out) may take more levels at
    // the coarser spacing: the most it could take is counted.
    const int levels = std::max(coarser->run.coarseLevels.value_or(0), automaticLevels(*coarser));
    double nodes = 1;
    for (int a = 0; a < dimension; ++a)
      nodes *= std::ceil(double(e.block[a]) * double(q) / double(p)) + 2;
    const double total =
        fixed + bytesPerNode(*coarser, levels, e.decompositionRanks) * nodes * e.ranks;
    if (total > *e.available) continue;
    if (chosen)
      text += fmt::format(" m with run.coarse_levels = {}", levels);
    else
      text += " m";
    return Coarser{text, coarser->domain.sizeText(), total};
  }
  return std::nullopt;
}

}  // namespace

double bytesPerNode(const CaseConfig& c, int coarseLevels, int ranks) {
  const bool threeD = c.domain.threeD();
  const NodeBytes& n = threeD ? k3D : k2D;
  // What every phase holds: the lattice, the steady check, the bed. Single precision stores the
  // populations as floats (f_i - w_i, lbm/precision.h): 4 bytes each instead of 8, 36 and 76
  // bytes per node, and the tracer's solute populations (20 and 28); the rest (the steady check,
  // the bed, the outputs, the solute's velocity and flags) is the same.
  const bool single = c.fluid.precision == lbm::Precision::Single;
  const double lattice = single ? n.lattice / 2.0 : n.lattice;
  const double tracer = single ? n.tracer - n.solutePopulations / 2.0 : n.tracer;
  const double flow = lattice + n.steady + (c.hasSolids() ? n.bed : 0.0);
  const double output = c.output.vtk ? kVtkOutputBytes : kPartWriteBytes;
  double peak = flow + output;
  if (c.tracer.enabled) peak = std::max(peak, flow + tracer);
  // The leach (coupling/run/leach_run.h): two solute lattices of the tracer's kind (the reagent's
  // and the product's), the particles' and the walls' solid flags (3 bytes) and, at a snapshot,
  // both species' concentrations (16), or, when it starts, the carrier's fit on rank 0 (the whole
  // lattice's: every rank's block).
  if (c.leach.enabled) {
    const double carrier = (threeD ? kCarrierBytes3D : kCarrierBytes2D) * double(ranks);
    peak = std::max(peak, flow + 2.0 * tracer + 3.0 + std::max(16.0, carrier));
  }
  if (coarseLevels > 0) {
    // The coarse start's lattices (coarse_start.h) run beside the fine one, its bed mapped,
    // before the fine one steps: each level the fine figures on a quarter (2D) or an eighth (3D)
    // of the nodes of the level above, and the first one's flow handed over a field at a time,
    // the whole coarse field on every rank (the gather's two copies on the first): 16 bytes per
    // coarse node.
    const double shrink = threeD ? 0.125 : 0.25;
    double share = 0.0, level = 1.0;
    for (int l = 0; l < coarseLevels; ++l) share += (level *= shrink);
    const double coarse = flow - n.steady + share * flow + 16.0 * shrink * double(ranks);
    peak = std::max(peak, coarse);
  }
  return peak;
}

MemoryEstimate estimateMemory(const CaseConfig& c, const lbm::Decomposition& d,
                              std::size_t particles, std::uint64_t stackVoxels) {
  MemoryEstimate e;
  e.bytesPerNode = bytesPerNode(c, c.run.coarseLevels.value_or(0), d.size());
  e.decompositionRanks = d.size();
  const lbm::Box& box = d.local();
  double nodes = double(box.nx + 2) * double(box.ny + 2) * (c.domain.threeD() ? box.nz + 2 : 1);
  double mine = e.bytesPerNode * nodes + kParticleBytes * double(particles) + kLibraryBytes +
                kStackBytesPerVoxel * double(stackVoxels);
  MPI_Comm node;
  MPI_Comm_split_type(d.comm(), MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &e.ranks);
  double sum = 0;
  MPI_Allreduce(&mine, &sum, 1, MPI_DOUBLE, MPI_SUM, node);
  MPI_Comm_free(&node);
  // The largest over the ranks: every rank decides alike.
  double largest[3] = {nodes, mine, sum};
  MPI_Allreduce(MPI_IN_PLACE, largest, 3, MPI_DOUBLE, MPI_MAX, d.comm());
  e.nodesPerRank = largest[0];
  e.perRank = largest[1];
  e.total = largest[2];
  e.block = {box.nx, box.ny, c.domain.threeD() ? box.nz : 1};
  MPI_Allreduce(MPI_IN_PLACE, e.block.data(), 3, MPI_INT, MPI_MAX, d.comm());
  // The smallest available memory over the ranks, and where the rank that has it read it.
  const std::optional<MemoryLimit> here = availableMemory();
  struct {
    double bytes;
    int rank;
  } least{here ? here->bytes : std::numeric_limits<double>::infinity(), 0};
  MPI_Comm_rank(d.comm(), &least.rank);
  MPI_Allreduce(MPI_IN_PLACE, &least, 1, MPI_DOUBLE_INT, MPI_MINLOC, d.comm());
  if (std::isfinite(least.bytes)) {
    e.available = least.bytes;
    e.availableSource = broadcast(here ? here->source : std::string(), d.comm(), least.rank);
  }
  return e;
}

double estimatePerRank(const CaseConfig& c, std::array<int, 3> grid, std::size_t particles,
                       int ranks) {
  const int d = c.domain.threeD() ? 3 : 2;
  const std::array<int, 3> n{c.domain.nx, c.domain.ny, d == 3 ? c.domain.nz : 1};
  double nodes = 1;
  for (int a = 0; a < d; ++a) nodes *= double((n[a] + grid[a] - 1) / grid[a] + 2);
  return bytesPerNode(c, c.run.coarseLevels.value_or(0), ranks) * nodes +
         kParticleBytes * double(particles) + kLibraryBytes;
}

std::optional<MemoryLimit> availableMemory(const fs::path& proc, const fs::path& cgroup) {
  std::optional<MemoryLimit> best;
  const double ownResident = keyedValue(proc / "self" / "status", "VmRSS:").value_or(0.0) * 1024;
  // The process's path in each hierarchy: "0::PATH" (v2), "ID:CONTROLLERS:PATH" (v1).
  std::optional<std::string> v2Path, v1Path;
  std::ifstream lines(proc / "self" / "cgroup");
  for (std::string line; std::getline(lines, line);) {
    const auto first = line.find(':');
    const auto second = first == std::string::npos ? first : line.find(':', first + 1);
    if (second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    const std::string path = line.substr(second + 1);
    if (line.compare(0, first, "0") == 0 && controllers.empty()) v2Path = path;
    if (namesMemory(controllers)) v1Path = path;
  }
  std::error_code ec;
  // cgroup v2: mounted at CGROUP, or at CGROUP/unified beside the v1 hierarchies.
  for (const fs::path& mount : {cgroup, cgroup / "unified"}) {
    if (!fs::exists(mount / "cgroup.controllers", ec)) continue;
    cgroupV2Limits(cgroupChain(mount, v2Path.value_or("/")), ownResident, best);
    break;
  }
  // cgroup v1: the memory controller's hierarchy, CGROUP/memory (or a folder of controllers
  // that holds it, "memory,cpu").
  fs::path v1Mount;
  if (fs::is_directory(cgroup / "memory", ec)) {
    v1Mount = cgroup / "memory";
  } else {
    for (fs::directory_iterator it(cgroup, ec), end; !ec && it != end; it.increment(ec)) {
      if (namesMemory(it->path().filename().string()) && fs::is_directory(it->path(), ec)) {
        v1Mount = it->path();
        break;
      }
    }
  }
  if (!v1Mount.empty())
    cgroupV1Limits(cgroupChain(v1Mount, v1Path.value_or("/")), ownResident, best);
  if (const auto kb = keyedValue(proc / "meminfo", "MemAvailable:"); kb && *kb > 0)
    tighten(best, *kb * 1024.0, fmt::format("MemAvailable of {}", (proc / "meminfo").string()));
  return best;
}

void checkMemory(const CaseConfig& c, const MemoryEstimate& e) {
  const std::optional<double>& available = e.available;
  if (!available || e.total <= *available) return;
  // The finest spacing that fits and that the case takes (a spacing that only fits, the lattice
  // scaled as 1 / dx^2 or 1 / dx^3, is seldom a whole divisor of the domain).
  const std::optional<Coarser> coarser = finestFittingDx(c, e);
  const std::string advice =
      coarser ? fmt::format(
                    "increase domain.dx (domain.dx = {} would fit: {} nodes, an estimated "
                    "{}; the finest spacing that fits and divides the domain into whole "
                    "nodes) or run on more nodes",
                    coarser->dx, coarser->size, formatBytes(coarser->total))
              : std::string(
                    "no coarser domain.dx that divides the domain into whole nodes "
                    "fits: run on more nodes or change the domain's lengths");
  throw InputError(
      c.sourceFile, "domain.dx",
      fmt::format("{} m gives {} nodes; the run needs an estimated {} ({:.0f} bytes per "
                  "node x {:.4g} nodes per rank x {} rank(s) on this node, plus particles and "
                  "libraries), more than the {} of memory available to the process ({}); {}",
                  c.domain.dx, c.domain.sizeText(), formatBytes(e.total), e.bytesPerNode,
                  e.nodesPerRank, e.ranks, formatBytes(*available),
                  e.availableSource.empty() ? std::string("the cgroup limit or MemAvailable")
                                            : e.availableSource,
                  advice));
}

std::string describeMemory(const MemoryEstimate& e) {
  return fmt::format(
      "memory: an estimated {} ({:.0f} bytes per node x {:.4g} nodes per rank x {} rank(s) on "
      "this node, plus particles and libraries); {}",
      formatBytes(e.total), e.bytesPerNode, e.nodesPerRank, e.ranks,
      e.available ? fmt::format("{} available{}", formatBytes(*e.available),
                                e.availableSource.empty() ? std::string()
                                                          : fmt::format(" ({})", e.availableSource))
                  : std::string("the memory available is unknown"));
}

std::string formatBytes(double bytes) {
  if (bytes >= 1e9) return fmt::format("{:.3g} GB", bytes / 1e9);
  if (bytes >= 1e6) return fmt::format("{:.3g} MB", bytes / 1e6);
  return fmt::format("{:.3g} kB", bytes / 1e3);
}

}  // namespace lbdem::coupling
