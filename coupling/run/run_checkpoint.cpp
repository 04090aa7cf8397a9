#include "run_checkpoint.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "checked_write.h"
#include "checkpoint.h"
#include "engine_factory.h"
#include "mpi_text.h"
#include "output_folder.h"
#include "particle_exchange.h"
#include "particle_file.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

constexpr int kCheckpointFormat = io::kCheckpointFormat;

io::GridGeometry gridOf(const CaseConfig& config) {
  io::GridGeometry g{config.domain.nx, config.domain.ny, config.domain.dx};
  g.nz = config.domain.nz;
  return g;
}

bool complete(const fs::path& p) {
  return fs::is_regular_file(p / "state.json") && fs::is_regular_file(p / "lattice.h5");
}

// The keys of the case that may change on a restart (docs/checkpoints.md); every other key,
// and every input file, defines the state a checkpoint holds.
bool changeableOnRestart(const std::string& key) {
  static const char* const keys[] = {"run.end_time", "run.max_steps", "run.steady_tolerance",
                                     "run.progress_interval", "run.checkpoint_interval"};
  for (const char* k : keys) {
    if (key == k) return true;
  }
  return key.rfind("output.", 0) == 0 || key.rfind("parallel.", 0) == 0 ||
         key.rfind("tracer.", 0) == 0;  // the tracer test follows the flow; none of its state
}

// A key that checkpoints of earlier lbdem versions do not record, with the value those runs
// had (null for any other key: then its absence is a change).
nlohmann::json addedLater(const std::string& key) {
  if (key == "fluid.equilibrium") return "'compressible'";  // as toToml writes it
  return nullptr;
}

// section.key -> value text of the resolved case (toToml's lines), less the changeable keys.
nlohmann::json caseKeys(const std::string& toml) {
  nlohmann::json keys = nlohmann::json::object();
  std::istringstream in(toml);
  std::string line, section;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    line = line.substr(first);
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    const std::string key = (section.empty() ? "" : section + ".") + line.substr(0, eq);
    if (!changeableOnRestart(key)) keys[key] = line.substr(eq + 3);
  }
  return keys;
}

// The input files of the case that define its state (the bed, the image, the decks).
std::vector<std::pair<std::string, std::string>> inputFiles(const CaseConfig& c) {
  std::vector<std::pair<std::string, std::string>> files;
  auto add = [&](const char* key, const std::string& path) {
    if (!path.empty()) files.emplace_back(key, path);
  };
  add("particles.file", c.particles.file);
  add("packing.file", c.packing.file);
  add("packing.image", c.packing.image);
  add("packing.deck", c.packing.deck);
  add("dem.deck", c.dem.deck);
  return files;
}

nlohmann::json digestJson(const io::FileDigest& d) {
  return {{"bytes", d.bytes}, {"fnv1a64", io::hex64(d.fnv1a)}};
}

// What the checkpoint records of the inputs (state.json "inputs").
nlohmann::json inputsOf(const CaseConfig& config) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [key, path] : inputFiles(config)) {
    nlohmann::json f = {{"path", path}};
    try {
      f.update(digestJson(io::digestFile(path)));
    } catch (const std::exception&) {
      f["bytes"] = nullptr;  // unreadable now: a restart compares it as such
    }
    files[key] = f;
  }
  return {{"case", caseKeys(toToml(config))}, {"files", files}};
}

// state.json's checksum of its own contents: FNV-1a of the compact JSON of every other key.
constexpr const char* kStateChecksum = "state_fnv1a64";
std::string stateChecksum(const nlohmann::json& withoutIt) {
  return io::hex64(io::fnv1a(withoutIt.dump()));
}

// A damaged checkpoint: "" when every file state.json lists has its recorded size and
// checksum (a checkpoint without checksums, of an older lbdem, passes), else what is wrong.
std::string damage(const fs::path& checkpoint) {
  nlohmann::json state;
  try {
    std::ifstream in(checkpoint / "state.json");
    state = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return fmt::format("{}: unreadable or empty", (checkpoint / "state.json").string());
  }
  const fs::path stateFile = checkpoint / "state.json";
  if (state.is_object() && state.contains(kStateChecksum)) {
    const nlohmann::json recorded = state[kStateChecksum];
    state.erase(kStateChecksum);
    if (!recorded.is_string() || recorded.get<std::string>() != stateChecksum(state)) {
      return fmt::format("{}: its contents differ from the checksum it records (damaged)",
                         stateFile.string());
    }
  }
  if (!state.is_object() || !state.contains("checksums")) return {};
  if (!state["checksums"].is_object()) {
    return fmt::format("{}: its checksums are not a table of files (damaged)", stateFile.string());
  }
  for (const auto& [name, want] : state["checksums"].items()) {
    const fs::path file = checkpoint / name;
    io::FileDigest got;
    try {
      got = io::digestFile(file);
    } catch (const std::exception& e) {
      return e.what();
    }
    const auto bytes = want.value("bytes", std::uintmax_t(0));
    if (got.bytes != bytes) {
      return fmt::format("{}: {} bytes, state.json records {} (truncated or damaged)",
                         file.string(), got.bytes, bytes);
    }
    if (io::hex64(got.fnv1a) != want.value("fnv1a64", std::string())) {
      return fmt::format("{}: its checksum differs from the one state.json records (damaged)",
                         file.string());
    }
  }
  return {};
}

// solid_mapped.csv: where each disk (sphere) was when its cells were last computed (lattice
// units): x,y,r,container in 2D, x,y,z,r,container in 3D.
std::vector<lbm::Disk> readMappedDisks(const fs::path& checkpoint, int dimension) {
  std::vector<lbm::Disk> mapped;
  std::ifstream in(checkpoint / "solid_mapped.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    lbm::Disk d;
    int container = 0;
    const bool read =
        dimension == 3
            ? std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%d", &d.x, &d.y, &d.z, &d.r, &container) ==
                  5
            : std::sscanf(line.c_str(), "%lf,%lf,%lf,%d", &d.x, &d.y, &d.r, &container) == 4;
    if (!read || container < 0 || container > int(lbm::Container::Cylinder)) {
      throw InputError((checkpoint / "solid_mapped.csv").string(), "--restart",
                       fmt::format("unreadable line \"{}\"", line));
    }
    d.container = lbm::Container(container);
    mapped.push_back(d);
  }
  return mapped;
}

// A coupled restart: LIGGGHTS after the deck must be where it was when it wrote the file: at
// the same DEM step (state.json's dem_step), with the bed of particles.csv (written with 17
// digits, so equality is exact). Anything else means the deck did not read ${restart_file},
// or changed the bed after it. Collective; throws InputError.
void checkRestoredDem(const fs::path& checkpoint, const std::vector<Particle>& bed,
                      long long demStep, const std::string& deck, int dimension, MPI_Comm comm) {
  std::string error;
  long long saved = -1;
  if (isRoot(comm)) {
    try {
      std::ifstream in(checkpoint / "state.json");
      saved = nlohmann::json::parse(in).at("dem_step").get<long long>();
    } catch (const std::exception& e) {
      error =
          fmt::format("state.json: no dem_step, LIGGGHTS' step at the checkpoint ({})", e.what());
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(checkpoint.string(), "--restart", error);
  MPI_Bcast(&saved, 1, MPI_LONG_LONG, 0, comm);
  const std::string hint = fmt::format(
      "with restarting = 1 the deck ({}) must read the checkpoint's state with `read_restart "
      "${{restart_file}}` instead of creating its box and atoms, and then run no DEM steps and "
      "change no atom (liggghts_inputs/README.md)",
      deck);
  if (demStep != saved) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("LIGGGHTS is at DEM step {} after the deck, the checkpoint's "
                                 "LIGGGHTS was at step {}: {}",
                                 demStep, saved, hint));
  }
  std::vector<Particle> kept;
  if (fs::exists(checkpoint / "particles.csv")) {
    kept = readParticleFile((checkpoint / "particles.csv").string(), dimension);
  }
  if (kept.size() != bed.size()) {
    throw InputError(checkpoint.string(), "--restart",
                     fmt::format("LIGGGHTS holds {} particles after the deck, particles.csv {}: {}",
                                 bed.size(), kept.size(), hint));
  }
  for (std::size_t k = 0; k < bed.size(); ++k) {
    const Particle &a = bed[k], &b = kept[k];
    if (a.id != b.id || a.x != b.x || a.y != b.y || a.radius != b.radius || a.vx != b.vx ||
        a.vy != b.vy || a.omega != b.omega || a.z != b.z || a.vz != b.vz || a.omegaX != b.omegaX ||
        a.omegaY != b.omegaY) {
      throw InputError(
          checkpoint.string(), "--restart",
          fmt::format("particle {} after the deck: id {}, centre ({:.17g}, {:.17g}) m, r {:.17g} "
                      "m, v ({:.17g}, {:.17g}) m/s, omega {:.17g} rad/s; particles.csv: id {}, "
                      "({:.17g}, {:.17g}), {:.17g}, ({:.17g}, {:.17g}), {:.17g}: {}",
                      k + 1, a.id, a.x, a.y, a.radius, a.vx, a.vy, a.omega, b.id, b.x, b.y,
                      b.radius, b.vx, b.vy, b.omega, hint));
    }
  }
}

// The lattice part: the populations, the side conditions, the loop's state and a tracer
// test's populations; returns the checkpoint's step.
long restoreLattice(const CaseConfig& config, const fs::path& checkpoint, RunState s,
                    RestoredRun& restored) {
  const MPI_Comm comm = s.solver.decomposition().comm();
  const lbm::Box& box = s.solver.decomposition().local();
  const lbm::Units& u = config.units;
  io::CheckpointReader reader(comm, checkpoint / "lattice.h5", gridOf(config), box);
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"dx", u.dx()}, {"tau", u.tau()}, {"nu", u.nu()}}) {
    const double stored = reader.number(name);
    if (std::abs(stored - value) > 1e-12 * std::abs(value)) {
      throw InputError(checkpoint.string(), "--restart",
                       fmt::format("the checkpoint has {} = {:.10g} (lattice units for tau), the "
                                   "case {:.10g}: a checkpoint of another case",
                                   name, stored, value));
    }
  }
  if ((reader.number("particles") > 0) != s.coupler.hasParticles()) {
    throw InputError(checkpoint.string(), "--restart",
                     s.coupler.hasParticles() ? "the case has particles, the checkpoint none"
                                              : "the checkpoint has particles, the case none");
  }
  const long step = long(reader.number("step"));
  s.solver.restorePopulations(reader.array("populations", s.solver.velocities()), step);
  const bool threeD = config.domain.threeD();
  for (int index = 0; index < 2 * config.domain.dimension; ++index) {
    const lbm::Side side = lbm::Side(index);
    lbm::SideCondition sc = s.solver.parameters().sides[index];
    const std::string name = lbm::sideName(side);
    sc.density = reader.number("side_" + name + "_density");
    sc.velocity = {reader.number("side_" + name + "_velocity_x"),
                   reader.number("side_" + name + "_velocity_y"),
                   threeD ? reader.number("side_" + name + "_velocity_z") : 0.0};
    s.solver.setSide(side, sc);
  }
  s.irrigation.restore(reader);
  s.steady.restore(reader, box.nx, box.ny, box.nz);
  s.massStart = reader.number("mass_start");
  s.packing.count = std::size_t(reader.number("packing_count"));
  s.packing.porosityContact = reader.number("packing_porosity_contact");
  s.packing.porosityHydraulic = reader.number("packing_porosity_hydraulic");
  s.packing.scale = reader.number("packing_scale");
  restored.converged = reader.has("steady_converged") && reader.number("steady_converged") > 0.0;
  if (reader.hasArray("tracer_populations")) {
    restored.tracer.emplace();
    restored.tracer->step = long(reader.number("tracer_step"));
    restored.tracer->populations =
        reader.array("tracer_populations", config.domain.threeD() ? 7 : 5);
  }
  return step;
}

// loads.csv: the loads on each particle at the checkpoint's step (none where it has none).
std::vector<HydrodynamicLoad> readLoads(const fs::path& checkpoint, std::size_t particles) {
  std::vector<HydrodynamicLoad> loads;
  std::ifstream in(checkpoint / "loads.csv");
  if (!in) return loads;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'f') continue;
    HydrodynamicLoad l;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &l.fx, &l.fy, &l.fz, &l.torqueX,
                    &l.torqueY, &l.torque) != 6) {
      throw std::runtime_error(
          fmt::format("{}: unreadable line \"{}\"", (checkpoint / "loads.csv").string(), line));
    }
    loads.push_back(l);
  }
  if (loads.size() != particles) {
    throw std::runtime_error(fmt::format("{}: {} loads for {} particles",
                                         (checkpoint / "loads.csv").string(), loads.size(),
                                         particles));
  }
  return loads;
}

// tracer.json: the rest of a tracer test's state (collective: the root reads it, every rank
// takes its block's counts; on another number of ranks the root holds the totals).
void restoreTracer(const fs::path& checkpoint, MPI_Comm comm, TracerProgress& t) {
  const fs::path file = checkpoint / "tracer.json";
  std::string text, error;
  if (isRoot(comm)) {
    std::ifstream in(file);
    std::ostringstream all;
    all << in.rdbuf();
    text = all.str();
    if (!in)
      error = fmt::format("{}: missing or unreadable (the tracer test's state)", file.string());
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(checkpoint.string(), "--restart", error);
  text = broadcast(text, comm);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.at("step").get<long>() != t.step) throw std::runtime_error("another tracer step");
    const auto counts = j.at("counts").get<std::vector<double>>();
    const int saved = j.at("ranks").get<int>();
    const std::size_t n = t.counts.size();
    if (saved < 1 || counts.size() != n * std::size_t(saved))
      throw std::runtime_error("counts of another size");
    t.counts.fill(0.0);
    if (saved == ranks) {
      for (std::size_t k = 0; k < n; ++k) t.counts[k] = counts[std::size_t(rank) * n + k];
    } else if (rank == 0) {
      for (std::size_t k = 0; k < counts.size(); ++k) t.counts[k % n] += counts[k];
    }
    t.times = j.at("times_s").get<std::vector<double>>();
    t.concentration = j.at("concentration").get<std::vector<double>>();
    if (t.times.size() != t.concentration.size()) throw std::runtime_error("a curve cut short");
    t.before = j.at("before").get<double>();
    t.keys = j.at("keys").get<std::string>();
  } catch (const std::exception& e) {
    throw InputError(file.string(), "--restart",
                     fmt::format("not a tracer test's state ({})", e.what()));
  }
}

}  // namespace

RunCheckpoints::RunCheckpoints(const CaseConfig& config, RunState state, fs::path outDir)
    : config_(config), state_(state), outDir_(std::move(outDir)) {
  if (isRoot(state.solver.decomposition().comm())) inputs_ = inputsOf(config);
  if (config.run.checkpointInterval) {
    every_ = std::max(1L, long(std::lround(*config.run.checkpointInterval / config.units.dt())));
  }
}

fs::path RunCheckpoints::write(const TracerProgress* tracer) const {
  const lbm::FluidSolver& solver = state_.solver;
  const Coupler& coupler = state_.coupler;
  const MPI_Comm comm = solver.decomposition().comm();
  const bool root = isRoot(comm);
  const lbm::Units& u = config_.units;
  const long step = solver.stepCount();
  const std::string name = tracer
                               ? fmt::format("checkpoint_{:08d}_tracer_{:08d}", step, tracer->step)
                               : fmt::format("checkpoint_{:08d}", step);
  const fs::path done = outDir_ / name;
  const fs::path tmp = outDir_ / (name + ".tmp");
  // The loads of the last step (collective), which a restart with nothing to run reports.
  const std::vector<HydrodynamicLoad> loads =
      coupler.engine() ? coupler.loads() : std::vector<HydrodynamicLoad>();
  // Every block's counts through the sides, on the root.
  std::vector<double> counts;
  if (tracer) {
    counts.resize(root ? tracer->counts.size() * std::size_t(solver.decomposition().size()) : 0);
    MPI_Gather(tracer->counts.data(), int(tracer->counts.size()), MPI_DOUBLE, counts.data(),
               int(tracer->counts.size()), MPI_DOUBLE, 0, comm);
  }
  std::string error;
  if (root) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp, ec);
    if (ec) error = fmt::format("{}: {}", tmp.string(), ec.message());
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw io::WriteError(error);

  std::vector<double> f;
  solver.populations(f);
  io::CheckpointContents c;
  c.arrays.push_back({"populations", solver.velocities(), f.data(), "lattice units"});
  state_.steady.save(c);
  state_.irrigation.save(c);
  c.numbers["step"] = double(step);
  c.numbers["time"] = step * u.dt();
  c.numbers["dx"] = u.dx();
  c.numbers["tau"] = u.tau();
  c.numbers["nu"] = u.nu();
  c.numbers["mass_start"] = state_.massStart;
  c.numbers["particles"] = double(coupler.particles().size());
  c.numbers["packing_count"] = double(state_.packing.count);
  c.numbers["packing_porosity_contact"] = state_.packing.porosityContact;
  c.numbers["packing_porosity_hydraulic"] = state_.packing.porosityHydraulic;
  c.numbers["packing_scale"] = state_.packing.scale;
  c.numbers["steady_converged"] = state_.steady.converged() ? 1.0 : 0.0;
  if (tracer) {
    c.arrays.push_back({"tracer_populations", config_.domain.threeD() ? 7 : 5,
                        tracer->populations.data(), "lattice units"});
    c.numbers["tracer_step"] = double(tracer->step);
  }
  for (int index = 0; index < 2 * config_.domain.dimension; ++index) {
    const lbm::SideCondition& sc = solver.parameters().sides[index];
    const std::string name = lbm::sideName(lbm::Side(index));
    c.numbers["side_" + name + "_density"] = sc.density;
    c.numbers["side_" + name + "_velocity_x"] = sc.velocity[0];
    c.numbers["side_" + name + "_velocity_y"] = sc.velocity[1];
    if (config_.domain.threeD()) c.numbers["side_" + name + "_velocity_z"] = sc.velocity[2];
  }
  c.texts = {{"case", toToml(config_)}, {"case_file", config_.sourceFile}};
  // On any failure the partial folder goes (the previous checkpoint stays as it was) and
  // every rank throws io::WriteError with the one line "PATH: reason".
  auto discard = [&]() {
    if (root) {
      std::error_code ignore;
      fs::remove_all(tmp, ignore);
    }
  };
  try {
    io::writeCheckpointFile(comm, tmp / "lattice.h5", gridOf(config_),
                            solver.decomposition().local(), c);
  } catch (const std::exception&) {
    discard();
    throw;
  }

  // The DEM's own state: LIGGGHTS writes its restart file (collective; a prescribed bed has
  // none). It re-initialises LIGGGHTS, which then goes on as a run started from the file
  // would (LiggghtsEngine::writeRestart).
  DemEngine* engine = state_.coupler.engine();
  const bool demRestart = engine && engine->writeRestart((tmp / "liggghts.restart").string());

  if (root) {
    try {
      std::vector<std::string> files = {"lattice.h5"};
      if (!coupler.particles().empty()) {
        writeParticleFile((tmp / "particles.csv").string(), coupler.particles(),
                          config_.domain.dimension);
        files.push_back("particles.csv");
      }
      if (coupler.solids()) {
        const bool threeD = config_.domain.threeD();
        std::string text = fmt::format(
            "# lbdem: where each particle was when its cells were last computed (lattice "
            "units)\n{}\n",
            threeD ? "x,y,z,r,container" : "x,y,r,container");
        for (const lbm::Disk& d : coupler.solids()->mappedDisks()) {
          text +=
              threeD ? fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{}\n", d.x, d.y, d.z, d.r,
                                   int(d.container))
                     : fmt::format("{:.17g},{:.17g},{:.17g},{}\n", d.x, d.y, d.r, int(d.container));
        }
        writeAtomically(tmp / "solid_mapped.csv", text);
        files.push_back("solid_mapped.csv");
      }
      if (demRestart) {
        io::syncPath(tmp / "liggghts.restart");  // LIGGGHTS wrote it; now on the disk
        files.push_back("liggghts.restart");
      }
      if (!loads.empty()) {
        std::string text = fmt::format(
            "# lbdem: the loads on each particle at step {}, SI ({})\n"
            "fx,fy,fz,torque_x,torque_y,torque_z\n",
            step, config_.domain.threeD() ? "N, N m" : "per unit depth: N/m, N");
        for (const HydrodynamicLoad& l : loads) {
          text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", l.fx, l.fy, l.fz,
                              l.torqueX, l.torqueY, l.torque);
        }
        writeAtomically(tmp / "loads.csv", text);
        files.push_back("loads.csv");
      }
      if (tracer) {
        const nlohmann::json t = {{"step", tracer->step},
                                  {"ranks", solver.decomposition().size()},
                                  {"counts", counts},
                                  {"times_s", tracer->times},
                                  {"concentration", tracer->concentration},
                                  {"before", tracer->before},
                                  {"keys", tracer->keys}};
        writeAtomically(tmp / "tracer.json", t.dump() + "\n");
        files.push_back("tracer.json");
      }
      // state.json last: the size and checksum of every file, read back from the disk.
      nlohmann::json checksums = nlohmann::json::object();
      for (const std::string& name : files) {
        checksums[name] = digestJson(io::digestFile(tmp / name));
      }
      nlohmann::json state = {{"format", kCheckpointFormat},
                              {"step", step},
                              {"time_s", step * u.dt()},
                              {"case", config_.sourceFile},
                              {"ranks", solver.decomposition().size()},
                              {"files", files},
                              {"checksums", checksums},
                              {"inputs", inputs_}};
      if (demRestart) {
        state["dem_substeps"] = config_.dem.subSteps;
        state["dem_step"] = engine->stepCount();
      }
      if (tracer) state["tracer_step"] = tracer->step;
      state[kStateChecksum] = stateChecksum(state);
      writeAtomically(tmp / "state.json", state.dump(2) + "\n");
      io::syncPath(tmp);
      std::error_code ec;
      fs::remove_all(done, ec);
      fs::rename(tmp, done, ec);
      if (ec) throw io::WriteError(fmt::format("{}: {}", done.string(), ec.message()));
      io::syncPath(outDir_);
      recordOutput(done);
      // Keep the two newest complete checkpoints.
      std::vector<fs::path> all;
      for (const auto& entry : fs::directory_iterator(outDir_)) {
        const std::string n = entry.path().filename().string();
        if (entry.is_directory() && n.rfind("checkpoint_", 0) == 0 &&
            entry.path().extension() != ".tmp" && complete(entry.path())) {
          all.push_back(entry.path());
        }
      }
      std::sort(all.begin(), all.end());
      for (std::size_t k = 0; k + 2 < all.size(); ++k) fs::remove_all(all[k], ec);
    } catch (const std::exception& e) {
      error = e.what();
      discard();
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw io::WriteError(error);
  return done;
}

fs::path findCheckpoint(const fs::path& from, MPI_Comm comm) {
  std::string found, error;
  // What keeps a complete checkpoint from being used: damage, or another format ("" if none).
  // Another format first: its state.json need not checksum itself as this one's does.
  auto problem = [](const fs::path& p) -> std::string {
    try {
      std::ifstream in(p / "state.json");
      const nlohmann::json state = nlohmann::json::parse(in);
      const int format =
          state.is_object() && state.contains("format") && state["format"].is_number_integer()
              ? state["format"].get<int>()
              : kCheckpointFormat;
      if (format != kCheckpointFormat) {
        return fmt::format("{}: checkpoint format {}; this lbdem reads format {}", p.string(),
                           format, kCheckpointFormat);
      }
    } catch (const std::exception&) {
      // unreadable: damage() says so
    }
    std::string d = damage(p);
    if (!d.empty()) return d;
    try {
      std::ifstream in(p / "state.json");
      const int format = nlohmann::json::parse(in).at("format").get<int>();
      if (format != kCheckpointFormat) {
        return fmt::format("{}: checkpoint format {}; this lbdem reads format {}", p.string(),
                           format, kCheckpointFormat);
      }
    } catch (const std::exception& e) {
      return fmt::format("{}/state.json: unreadable ({})", p.string(), e.what());
    }
    return {};
  };
  if (isRoot(comm)) {
    if (!fs::is_directory(from)) {
      error = "no such folder";
    } else if (complete(from)) {
      const std::string d = problem(from);
      if (d.empty()) {
        found = from.string();
      } else if (d.find("checkpoint format") != std::string::npos) {
        error = d;
      } else {
        error = fmt::format("a damaged checkpoint: {}", d);
      }
    } else if (fs::exists(from / "state.json") || fs::exists(from / "lattice.h5") ||
               from.filename().string().rfind("checkpoint_", 0) == 0) {
      error =
          fmt::format("an incomplete checkpoint: {} is missing (a run killed while writing it?)",
                      fs::exists(from / "state.json") ? "lattice.h5" : "state.json");
    } else {
      std::vector<fs::path> all;
      for (const auto& entry : fs::directory_iterator(from)) {
        const std::string n = entry.path().filename().string();
        if (entry.is_directory() && n.rfind("checkpoint_", 0) == 0 &&
            entry.path().extension() != ".tmp") {
          all.push_back(entry.path());
        }
      }
      std::sort(all.rbegin(), all.rend());
      std::vector<std::string> passed;  // the newer ones passed over, and why
      for (const fs::path& p : all) {
        const std::string why = complete(p) ? problem(p) : "lacks state.json or lattice.h5";
        if (why.empty()) {
          found = p.string();
          break;
        }
        passed.push_back(fmt::format("{} ({})", p.filename().string(), why));
      }
      if (found.empty()) {
        error = all.empty()
                    ? "holds no checkpoint (checkpoint_<step>/ folders; write them with "
                      "run.checkpoint_interval, or they are written at the end of every run)"
                    : fmt::format("holds no intact checkpoint: {}", fmt::join(passed, "; "));
      } else if (!passed.empty()) {
        fmt::print(stderr,
                   "lbdem: warning: --restart: continuing from {}, the newest intact checkpoint; "
                   "passed over {}\n",
                   fs::path(found).filename().string(), fmt::join(passed, "; "));
        std::fflush(stderr);
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(from.string(), "--restart", error);
  return broadcast(found, comm);
}

// The inputs that define the state must be those the checkpoint recorded (collective); throws
// InputError naming the file or key that changed. Checkpoints without the record pass.
void checkInputs(const CaseConfig& config, const fs::path& checkpoint, MPI_Comm comm) {
  std::string error, file, key;
  if (isRoot(comm)) {
    nlohmann::json saved;
    try {
      std::ifstream in(checkpoint / "state.json");
      saved = nlohmann::json::parse(in).value("inputs", nlohmann::json());
    } catch (const std::exception&) {
    }
    const nlohmann::json now = inputsOf(config);
    const std::string allowed =
        "a restart continues the state the checkpoint holds, so only run.end_time, "
        "run.max_steps, run.steady_tolerance, run.progress_interval, run.checkpoint_interval, "
        "output.*, parallel.* and tracer.* may change (docs/checkpoints.md)";
    if (saved.is_object() && saved.contains("files") && saved.contains("case")) {
      for (const auto& [k, f] : now["files"].items()) {
        const nlohmann::json was = saved["files"].value(k, nlohmann::json());
        if (was.is_null() || was.value("path", "") != f.value("path", "")) continue;  // a key
        if (was.value("bytes", nlohmann::json()) != f.value("bytes", nlohmann::json()) ||
            was.value("fnv1a64", "") != f.value("fnv1a64", "")) {
          file = f.value("path", "");
          key = k;
          error = fmt::format(
              "changed since {} was written ({} bytes then, {} now; its contents differ): {}",
              checkpoint.filename().string(), was.value("bytes", nlohmann::json()).dump(),
              f.value("bytes", nlohmann::json()).dump(), allowed);
          break;
        }
      }
      if (error.empty()) {
        nlohmann::json keys = saved["case"];
        for (const auto& [k, v] : now["case"].items()) {
          if (!keys.contains(k)) keys[k] = addedLater(k);
        }
        for (const auto& [k, was] : keys.items()) {
          const nlohmann::json is = now["case"].value(k, nlohmann::json());
          if (was == is) continue;
          file = config.sourceFile;
          key = k;
          error = fmt::format("{} then, {} now: changed since {} was written; {}",
                              was.is_null() ? "(absent)" : was.get<std::string>(),
                              is.is_null() ? "(absent)" : is.get<std::string>(),
                              checkpoint.filename().string(), allowed);
          break;
        }
      }
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(broadcast(file, comm), broadcast(key, comm), error);
}

RestoredRun restoreCheckpoint(const CaseConfig& config, const fs::path& checkpoint, RunState state,
                              const std::vector<Particle>& fileBed, const fs::path& outDir) {
  RestoredRun restored;
  try {
    restored.step = restoreLattice(config, checkpoint, state, restored);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }
  const long step = restored.step;
  if (restored.tracer)
    restoreTracer(checkpoint, state.solver.decomposition().comm(), *restored.tracer);
  if (!state.coupler.hasParticles()) {
    checkInputs(config, checkpoint, state.solver.decomposition().comm());
    return restored;
  }

  // The bed, then the solid field as it was (the positions its cells were computed at, not
  // where the disks are now).
  const MPI_Comm comm = state.solver.decomposition().comm();
  std::unique_ptr<DemEngine> engine;
  if (!config.dem.deck.empty()) {
    if (!fs::is_regular_file(checkpoint / "liggghts.restart")) {
      throw InputError(checkpoint.string(), "--restart",
                       "no liggghts.restart: the checkpoint holds no state of LIGGGHTS (written "
                       "by an lbdem that did not save it), so a run coupled to LIGGGHTS "
                       "(dem.deck) cannot continue from it");
    }
    engine = restartEngine(config, comm, checkpoint, outDir);
  } else if (config.packing.source != PackingSource::None) {
    engine = makeEngine(
        config, comm,
        readParticleFile((checkpoint / "particles.csv").string(), config.domain.dimension), outDir);
  } else {
    engine = makeEngine(config, comm, fileBed, outDir);
    engine->advance(int(step) * config.dem.subSteps);
  }
  if (!config.dem.deck.empty()) {
    checkRestoredDem(checkpoint, gatherBed(*engine, comm), engine->stepCount(), config.dem.deck,
                     config.domain.dimension, comm);
  }
  try {
    state.coupler.attachRestored(std::move(engine),
                                 readMappedDisks(checkpoint, config.domain.dimension));
  } catch (const std::invalid_argument& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }
  checkInputs(config, checkpoint, comm);
  std::string error;
  if (isRoot(comm)) {
    try {
      restored.loads = readLoads(checkpoint, state.coupler.particles().size());
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  error = broadcast(error, comm);
  if (!error.empty()) throw InputError(checkpoint.string(), "--restart", error);
  return restored;
}

}  // namespace lbdem::coupling
