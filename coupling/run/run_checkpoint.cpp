// Writing a run's checkpoints (RunCheckpoints): lattice.h5, particles.csv, solid_mapped.csv,
// liggghts.restart, loads.csv, tracer.json, leach.json and state.json last, under a temporary
// name renamed when complete, the two newest kept.
#include "run_checkpoint.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "checked_write.h"
#include "checkpoint.h"
#include "checkpoint_detail.h"
#include "liggghts_engine.h"
#include "mpi_text.h"
#include "output_folder.h"
#include "particle_file.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;
using namespace detail;

RunCheckpoints::RunCheckpoints(const CaseConfig& config, RunState state, fs::path outDir)
    : config_(config), state_(state), outDir_(std::move(outDir)) {
  if (isRoot(state.solver.decomposition().comm())) inputs_ = inputsOf(config);
  if (config.run.checkpointInterval) {
    every_ = std::max(1L, long(std::lround(*config.run.checkpointInterval / config.units.dt())));
  }
}

fs::path RunCheckpoints::write(const TracerProgress* tracer, const LeachProgress* leach) const {
  const lbm::FluidSolver& solver = state_.solver;
  const Coupler& coupler = state_.coupler;
  const MPI_Comm comm = solver.decomposition().comm();
  const bool root = isRoot(comm);
  const lbm::Units& u = config_.units;
  const long step = solver.stepCount();
  const std::string name =
      tracer  ? fmt::format("checkpoint_{:08d}_tracer_{:08d}", step, tracer->step)
      : leach ? fmt::format("checkpoint_{:08d}_leach_{:08d}", step, leach->step)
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
  std::vector<double> leachCounts;
  if (leach) {
    leachCounts.resize(root ? leach->counts.size() * std::size_t(solver.decomposition().size())
                            : 0);
    MPI_Gather(leach->counts.data(), int(leach->counts.size()), MPI_DOUBLE, leachCounts.data(),
               int(leach->counts.size()), MPI_DOUBLE, 0, comm);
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

  // The populations go to the file one direction at a time, through a buffer of one value per
  // node: no second copy of the lattice while the checkpoint is written.
  // In single precision the stored deviations f*_i - w_i (checkpoint_detail.h).
  io::CheckpointContents c;
  io::CellField populations;
  populations.name = populationArray(solver.precision());
  populations.components = solver.velocities();
  populations.units = populationUnits(solver.precision());
  populations.fill = [&solver](int i, double* values) { solver.population(i, values); };
  c.arrays.push_back(std::move(populations));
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
    io::CellField solute;
    solute.name = "tracer_populations";
    solute.components = config_.domain.threeD() ? 7 : 5;
    solute.units = "lattice units";
    if (tracer->population) {
      solute.fill = tracer->population;
    } else {
      solute.data = tracer->populations.data();
    }
    c.arrays.push_back(std::move(solute));
    c.numbers["tracer_step"] = double(tracer->step);
  }
  if (leach) {
    for (int lattice = 0; lattice < 2; ++lattice) {
      io::CellField solute;
      solute.name = lattice == 0 ? "leach_reagent_populations" : "leach_product_populations";
      solute.components = config_.domain.threeD() ? 7 : 5;
      solute.units = "lattice units (mol/m^3)";
      solute.fill = [leach, lattice](int i, double* values) {
        leach->population(lattice, i, values);
      };
      c.arrays.push_back(std::move(solute));
    }
    c.numbers["leach_step"] = double(leach->step);
  }
  for (int index = 0; index < 2 * config_.domain.dimension; ++index) {
    const lbm::SideCondition& sc = solver.parameters().sides[index];
    const std::string name = lbm::sideName(lbm::Side(index));
    c.numbers["side_" + name + "_density"] = sc.density;
    c.numbers["side_" + name + "_velocity_x"] = sc.velocity[0];
    c.numbers["side_" + name + "_velocity_y"] = sc.velocity[1];
    if (config_.domain.threeD()) c.numbers["side_" + name + "_velocity_z"] = sc.velocity[2];
  }
  c.texts = {{"case", toToml(config_)},
             {"case_file", config_.sourceFile},
             {kPrecisionKey, std::string(lbm::precisionName(solver.precision()))}};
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
  const bool settleRestart =
      state_.settle && *state_.settle &&
      (*state_.settle)->writeRestart((tmp / "settle_liggghts.restart").string());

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
      if (settleRestart) {
        io::syncPath(tmp / "settle_liggghts.restart");
        files.push_back("settle_liggghts.restart");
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
      if (leach) {
        const nlohmann::json j = {{"step", leach->step},
                                  {"solve_steps", leach->solveSteps},
                                  {"ranks", solver.decomposition().size()},
                                  {"counts", leachCounts},
                                  {"state", leach->state},
                                  {"recovery_csv", leach->csv},
                                  {"snapshots_written", leach->written},
                                  {"keys", leach->keys},
                                  {"settling", leach->settling}};
        writeAtomically(tmp / "leach.json", j.dump() + "\n");
        files.push_back("leach.json");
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
                              {kPrecisionKey, lbm::precisionName(solver.precision())},
                              {"files", files},
                              {"checksums", checksums},
                              {"inputs", inputs_}};
      if (demRestart) {
        state["dem_substeps"] = config_.dem.subSteps;
        state["dem_step"] = engine->stepCount();
      }
      if (tracer) state["tracer_step"] = tracer->step;
      if (leach) state["leach_step"] = leach->step;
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
      std::sort(all.begin(), all.end(), writtenBefore);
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

}  // namespace lbdem::coupling
