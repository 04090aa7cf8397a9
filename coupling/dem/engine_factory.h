#pragma once
// The DEM engine a case asks for, chosen in one place: LIGGGHTS on the case's deck (started,
// restarted from a checkpoint, or pouring a packing), or a prescribed bed without a deck. The
// rest of the driver sees DemEngine only (the pour also runs LIGGGHTS commands).

#include <mpi.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "case_config.h"
#include "dem_engine.h"
#include "liggghts_engine.h"

namespace lbdem::coupling {

// The pre-flight check of a deck (LiggghtsEngine::preflight, with the variables lbdem sets for
// it) as a refusal of the case key `key` ("dem.deck", or "packing.deck": a deck that only
// pours, of which no coupling fix, integrator or time step is asked). Returns its warnings
// ("KEY: DECK: ..."), e.g. the case keys the deck ignores.
std::vector<std::string> checkDeck(const CaseConfig& config, const std::string& deck,
                                   const char* key);

// Whether LIGGGHTS can write its restart files into the checkpoints under outDir (runs coupled
// to LIGGGHTS only); throws InputError for --out.
void checkDemOutput(const CaseConfig& config, const std::filesystem::path& outDir);

// The engine of a run (collective). With dem.deck: LIGGGHTS runs the deck, then the particles
// of `bed` are created as atoms of type 1 (log in outDir/liggghts.log). Without: `bed` as a
// prescribed bed, moving with its velocities where particles.motion says so.
std::unique_ptr<DemEngine> makeEngine(const CaseConfig& config, MPI_Comm comm,
                                      const std::vector<Particle>& bed,
                                      const std::filesystem::path& outDir);

// LIGGGHTS on dem.deck continuing from a checkpoint's LIGGGHTS restart file (collective): the
// deck runs with restarting = 1 and reads it (liggghts_inputs/README.md). Throws InputError
// naming the checkpoint.
std::unique_ptr<DemEngine> restartEngine(const CaseConfig& config, MPI_Comm comm,
                                         const std::filesystem::path& checkpoint,
                                         const std::filesystem::path& outDir);

// LIGGGHTS on packing.deck, which pours and settles a bed (collective; log in
// outDir/liggghts_packing.log).
std::unique_ptr<LiggghtsEngine> makePourEngine(const CaseConfig& config, MPI_Comm comm,
                                               const std::filesystem::path& outDir);

// The LIGGGHTS a shrinking-particle leach settles its bed on (the pour's, kept: bed_builder.h):
// without atom sorting, which LIGGGHTS 3.8 cannot do once particles are deleted ("Atom sorting
// has bin size = 0.0"). The command that turns it off, run on the pour's engine when it is kept.
inline constexpr const char* kSettleNoSorting = "atom_modify sort 0 0.0";
// The same continuing from a checkpoint's settle_liggghts.restart (collective): packing.deck
// with restarting = 1 (liggghts_inputs/README.md), sorting off before its first setup. Throws
// InputError naming the checkpoint.
std::unique_ptr<LiggghtsEngine> restartSettleEngine(const CaseConfig& config, MPI_Comm comm,
                                                    const std::filesystem::path& checkpoint,
                                                    const std::filesystem::path& outDir);

}  // namespace lbdem::coupling
