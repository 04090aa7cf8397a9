#include "engine_factory.h"

#include <fmt/format.h>

#include <algorithm>

#include "mpi_text.h"
#include "prescribed_engine.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

namespace {

// What lbdem sets for every deck (liggghts_inputs/README.md), then the deck's own variables.
// coupled: dem.deck (false: packing.deck, which only pours). outDir: the run folder, set as
// ${run_dir} (absolute; "." where there is none).
LiggghtsSetup deckSetup(const CaseConfig& config, const std::string& deck, const fs::path& log,
                        const std::vector<std::pair<std::string, double>>& own, bool coupled,
                        const fs::path& outDir) {
  const auto& d = config.dem;
  LiggghtsSetup setup;
  setup.deck = deck;
  setup.dimension = config.domain.dimension;
  setup.logFile = log.string();
  setup.coupled = coupled;
  if (!outDir.empty()) setup.runDir = fs::absolute(outDir).lexically_normal().string();
  setup.variables = {{"dt_dem", d.dt},
                     {"xmin", 0.0},
                     {"xmax", config.domain.width},
                     {"ymin", 0.0},
                     {"ymax", config.domain.height},
                     {"rho_p", d.density},
                     {"young", d.young},
                     {"poisson", d.poisson},
                     {"restitution", d.restitution},
                     {"friction", d.friction},
                     {"gx", d.gravity[0]},
                     {"gy", d.gravity[1]}};
  if (config.domain.threeD()) {
    setup.variables.insert(setup.variables.end(),
                           {{"zmin", 0.0}, {"zmax", config.domain.depth}, {"gz", d.gravity[2]}});
  }
  if (config.domain.threeD() && config.domain.cylinderDiameter) {
    // The lattice's cylinder (domain.cylinder_diameter about the box's axis), for a deck that
    // walls the particles in it (pour_cylinder3d.lmp): the pour follows the domain. The deck's
    // own variables, set after these, replace them (LIGGGHTS redefines an equal-style variable).
    setup.variables.insert(setup.variables.end(), {{"cyl_r", 0.5 * *config.domain.cylinderDiameter},
                                                   {"cyl_cx", 0.5 * config.domain.width},
                                                   {"cyl_cy", 0.5 * config.domain.height}});
  }
  setup.variables.insert(setup.variables.end(), own.begin(), own.end());
  return setup;
}

}  // namespace

std::vector<std::string> checkDeck(const CaseConfig& config, const std::string& deck,
                                   const char* key) {
  const bool pour = std::string(key) == "packing.deck";
  const LiggghtsSetup setup = deckSetup(
      config, deck, {}, pour ? config.packing.variables : config.dem.variables, !pour, {});
  try {
    std::vector<std::string> warnings = LiggghtsEngine::preflight(setup);
    for (auto& w : warnings) w = fmt::format("{}: {}", key, w);
    return warnings;
  } catch (const std::invalid_argument& e) {
    throw InputError(config.sourceFile, key, e.what());
  }
}

void checkDemOutput(const CaseConfig& config, const fs::path& outDir) {
  if (config.dem.deck.empty()) return;
  // Checkpoints hold LIGGGHTS' restart file, which LIGGGHTS must be able to name.
  try {
    LiggghtsEngine::checkRestartPath(
        (outDir / "checkpoint_00000000.tmp" / "liggghts.restart").string());
  } catch (const std::invalid_argument& e) {
    throw InputError(config.sourceFile, "--out",
                     fmt::format("{} (the checkpoints of a run coupled to LIGGGHTS go there): "
                                 "choose another output folder",
                                 e.what()));
  }
}

std::unique_ptr<DemEngine> makeEngine(const CaseConfig& config, MPI_Comm comm,
                                      const std::vector<Particle>& bed, const fs::path& outDir) {
  if (config.dem.deck.empty()) {
    const bool moving = config.particles.motion == ParticleMotion::Prescribed &&
                        config.packing.source == PackingSource::None;
    return std::make_unique<PrescribedEngine>(bed, config.units.dt(), moving);
  }
  std::unique_ptr<LiggghtsEngine> engine;
  try {
    engine = std::make_unique<LiggghtsEngine>(
        comm, deckSetup(config, config.dem.deck, outDir / "liggghts.log", config.dem.variables,
                        true, outDir));
  } catch (const std::invalid_argument& e) {
    throw InputError(config.sourceFile, "dem.deck", e.what());
  }
  if (!bed.empty()) {
    long tag = 0;
    for (const Particle& q : engine->particles()) tag = std::max(tag, q.id);
    MPI_Allreduce(MPI_IN_PLACE, &tag, 1, MPI_LONG, MPI_MAX, comm);
    for (const Particle& q : bed) {
      ++tag;
      engine->command(
          fmt::format("create_atoms 1 single {:.17g} {:.17g} {:.17g} units box", q.x, q.y, q.z));
      engine->command(fmt::format(
          "set atom {} diameter {:.17g} density {:.17g} vx {:.17g} vy {:.17g} omegaz {:.17g}", tag,
          2.0 * q.radius, config.dem.density, q.vx, q.vy, q.omega));
      if (config.domain.threeD()) {
        engine->command(fmt::format("set atom {} vz {:.17g} omegax {:.17g} omegay {:.17g}", tag,
                                    q.vz, q.omegaX, q.omegaY));
      }
    }
    engine->advance(0);
  }
  return engine;
}

std::unique_ptr<DemEngine> restartEngine(const CaseConfig& config, MPI_Comm comm,
                                         const fs::path& checkpoint, const fs::path& outDir) {
  LiggghtsSetup setup = deckSetup(config, config.dem.deck, outDir / "liggghts.log",
                                  config.dem.variables, true, outDir);
  setup.restartFile = fs::absolute(checkpoint / "liggghts.restart").lexically_normal().string();
  try {
    return std::make_unique<LiggghtsEngine>(comm, setup);
  } catch (const std::invalid_argument& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }
}

std::unique_ptr<LiggghtsEngine> makePourEngine(const CaseConfig& config, MPI_Comm comm,
                                               const fs::path& outDir) {
  const LiggghtsSetup setup =
      deckSetup(config, config.packing.deck, outDir / "liggghts_packing.log",
                config.packing.variables, false, outDir);
  if (isRoot(comm)) {
    fmt::print("packing: pouring with {} (log in {})\n", config.packing.deck, setup.logFile);
  }
  try {
    return std::make_unique<LiggghtsEngine>(comm, setup);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.sourceFile, "packing.deck", e.what());
  }
}

std::unique_ptr<LiggghtsEngine> restartSettleEngine(const CaseConfig& config, MPI_Comm comm,
                                                    const fs::path& checkpoint,
                                                    const fs::path& outDir) {
  LiggghtsSetup setup = deckSetup(config, config.packing.deck, outDir / "liggghts_packing.log",
                                  config.packing.variables, false, outDir);
  setup.restartFile =
      fs::absolute(checkpoint / "settle_liggghts.restart").lexically_normal().string();
  setup.afterDeck = {kSettleNoSorting};
  try {
    return std::make_unique<LiggghtsEngine>(comm, setup);
  } catch (const std::invalid_argument& e) {
    throw InputError(checkpoint.string(), "--restart", e.what());
  }
}

}  // namespace lbdem::coupling
