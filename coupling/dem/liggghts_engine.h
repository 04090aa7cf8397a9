#pragma once
// The DEM side run by LIGGGHTS 3.8 as a library: lbdem starts it on its communicator, sets the
// case's parameters as LIGGGHTS variables, runs the user's deck, and then drives it through the
// deck's `fix ID all couple/lb/onetoone`, whose per-atom force and torque arrays hold the
// hydrodynamic loads over the DEM steps. This file and liggghts_engine.cpp are the only code of
// lbdem that sees LIGGGHTS' headers.
//
// What a deck must contain (preflight() refuses the rest before LIGGGHTS starts, since LIGGGHTS
// ends the whole process on an error in a deck): for a 2D case (LiggghtsSetup::dimension = 2)
// `dimension 2`, and one `fix ID all couple/lb/onetoone` defined before `fix ID all enforce2d`
// (enforce2d then zeroes the z components after the coupling fix has added its loads); for a
// 3D case no other dimension than 3, one `fix ID all couple/lb/onetoone` and no enforce2d (the
// loads' z components and x, y torques act); an integrator, `timestep ${dt_dem}`, and no
// variable that neither lbdem nor the deck sets. A deck that only pours (coupled = false)
// needs neither the coupling fix nor the integrator nor lbdem's step. See liggghts_inputs/.
// To continue from a checkpoint (LiggghtsSetup::restartFile) a deck must also honour
// `restarting` / `restart_file`: read_restart in place of create_box, no atoms made, no steps
// run (liggghts_inputs/README.md, "Restarts"); lbdem checks the result, the engine does not.
//
// Output and errors: everything LIGGGHTS writes to its screen (the echoed commands, thermo,
// warnings, errors) goes to setup.logFile, one line at a time as written. Every line that starts
// with "ERROR" is also printed at once on stderr, prefixed "lbdem: LIGGGHTS error (see LOG): ",
// by every rank. That matters because LIGGGHTS 3.8.0 does not throw: an error found by all ranks
// (error->all, e.g. an unknown command) calls MPI_Finalize() and exit(1); one found by a single
// rank (error->one, e.g. `fix gravity` with a zero vector) calls MPI_Abort(world, 1), which
// kills the process at once (exit status 1 with one rank, no atexit handlers, stdio buffers
// lost). Both end the process with status 1; the message is on the terminal either way.

#include <mpi.h>

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dem_engine.h"

namespace LAMMPS_NS {
class LAMMPS;
class FixLbCouplingOnetoone;
}  // namespace LAMMPS_NS

namespace lbdem::coupling {

struct LiggghtsSetup {
  std::string deck;  // path of the user's input deck (relative paths in it: from the cwd)
  // Set as `variable NAME equal VALUE` (17 significant digits) before the deck runs; the deck
  // reads them as ${NAME}. Names: letters, digits and '_'.
  std::vector<std::pair<std::string, double>> variables;
  std::string logFile;  // LIGGGHTS' screen output (rank 0) goes here; the file is replaced
  // Restart: LIGGGHTS' restart file (write_restart) to continue from, or empty for a fresh
  // start. lbdem always sets two more variables before the deck: `restarting` (equal: 1 with a
  // restart file, 0 without) and `restart_file` (string: the path, or "none"). A deck then
  // reads the file with `read_restart ${restart_file}` instead of creating its box, and makes
  // no atoms and runs no steps (liggghts_inputs/README.md). The path may not contain blanks,
  // quotes or any of # $ & * % (LIGGGHTS' parser and its file-name wildcards).
  std::string restartFile;
  // advance() keeps LIGGGHTS' chatter of every `run` (thermo header, thermo lines, "Loop time")
  // out of the log, which would otherwise grow by a few lines per coupling step. ERROR and
  // WARNING lines always pass. The deck and the first setup run are always logged in full.
  bool quietRuns = true;
  // The case's dimension, 2 (disks, per unit depth) or 3 (spheres); the deck must have the
  // same `dimension` (LIGGGHTS' default, 3, needs no line).
  int dimension = 2;
  // A deck lbdem couples to the fluid (dem.deck): it needs the coupling fix, an integrator,
  // and its time step must be the variable dt_dem. false: a deck that only pours a packing
  // (packing.deck), of which none of this is asked.
  bool coupled = true;
  // The run folder, set as the string variable `run_dir` (empty: "."), so that the deck's
  // dumps and logs go there: `dump ... ${run_dir}/dump_*.txt`. A folder LIGGGHTS cannot take
  // as a word (blanks, quotes, # $ & * %) is refused if the deck reads ${run_dir}, and not
  // set otherwise.
  std::string runDir;
  // LIGGGHTS commands run after the deck and before the first setup run (`run 0`), e.g.
  // `atom_modify sort 0 0.0`, which must hold before the setup sorts the atoms.
  std::vector<std::string> afterDeck;
};

class LiggghtsEngine : public DemEngine {
 public:
  // Checks the deck (preflight) and the variable names, starts LIGGGHTS on comm (collective),
  // sets the variables (restarting, restart_file and run_dir too), runs the deck, finds the
  // couple/lb/onetoone fix and runs the setup (`run 0`), so that particles() is valid at once.
  // Throws std::invalid_argument for a deck preflight refuses, a bad variable name, one of the
  // names lbdem sets itself (restarting, restart_file, run_dir), a dimension other than 2 or 3,
  // a restart file that cannot be read or named to LIGGGHTS, a run folder LIGGGHTS cannot name
  // where the deck reads ${run_dir}, and, coupled, a deck that once run has no integrator or
  // steps by another time step than the variable dt_dem; std::runtime_error when the log
  // cannot be opened or the deck, once run, has another dimension than setup.dimension, has
  // no coupling fix (coupled) or more than one, one after enforce2d (2D) or an enforce2d (3D).
  // Without a coupling fix (a pour deck) setHydrodynamicLoads throws std::logic_error.
  LiggghtsEngine(MPI_Comm comm, const LiggghtsSetup& setup);
  ~LiggghtsEngine() override;
  LiggghtsEngine(const LiggghtsEngine&) = delete;
  LiggghtsEngine& operator=(const LiggghtsEngine&) = delete;

  // Owned atoms of this rank (ghost = false), then the ghost atoms it holds (ghost = true), in
  // LIGGGHTS' local order: id = atom tag, contact radius, z angular velocity; in 3D also z, vz,
  // omegaX and omegaY (left 0 in 2D). Local (not collective); ghosts are up to date after the
  // constructor and every advance().
  std::vector<Particle> particles() const override;

  // Loads for the atoms of the last particles() call, same order and count (throws
  // std::invalid_argument otherwise, std::logic_error when advance() or command() came since).
  // Writes fx, fy and the z torque (in 3D also fz and the x, y torques; in 2D the fix's z force
  // and x, y torques are set to 0) into the fix's arrays, for owned and ghost atoms, then sums
  // the ghosts' parts onto their owners (reverse communication: collective). The totals act on
  // every DEM step until the next call, the first half step of the next advance() included.
  void setHydrodynamicLoads(const std::vector<HydrodynamicLoad>& loads) override;

  // Runs `run N pre no post no` (collective), after a setup run (`run 0`) if command() was
  // called since the last one. advance(0) only does that setup, if due, and refreshes ghosts.
  void advance(int steps) override;

  double timestep() const override;  // update->dt [s]

  // Runs one LIGGGHTS command on every rank (collective), e.g. "set atom 1 vx 0.1". The next
  // advance() starts with a setup run. A LIGGGHTS error in it ends the process (see above).
  void command(const std::string& line);

  // `write_restart PATH` (collective): box, atoms (positions, velocities, angular velocities,
  // radii, masses as doubles), the contact history of the pair style and of the walls, and the
  // loads held in the coupling fix (its per-atom arrays, fix property/atom dragforce and
  // hdtorque, are stored with restart yes). write_restart re-initialises LIGGGHTS and migrates
  // the atoms, which invalidates the forces of the last step and the neighbour lists, so the
  // setup run (`run 0`, plus the held loads) follows at once: the forces then are exactly what
  // a run started from the file computes in its constructor, which is what makes a restarted
  // run repeat the run that wrote the file. Throws std::invalid_argument for a path LIGGGHTS
  // cannot take (see LiggghtsSetup::restartFile). Returns true.
  bool writeRestart(const std::string& path) override;

  // Throws std::invalid_argument "PATH: LIGGGHTS restart file: what is wrong" for a path
  // LIGGGHTS cannot take as a file name in a command (see LiggghtsSetup::restartFile). Defined
  // in liggghts_deck.cpp, with checkDeck.
  static void checkRestartPath(const std::string& path);

  // LIGGGHTS' step counter (update->ntimestep): the deck's own steps plus those of advance();
  // read_restart restores it.
  long long stepCount() const override;

  bool moves() const override { return true; }

  const std::string& logFile() const { return logFile_; }

  // Static pre-flight check of a deck's structure for a coupled case of the given dimension
  // (2 or 3), before LIGGGHTS could kill the process on it: the file can be read, has
  // `dimension 2` in 2D (in 3D `dimension 3` or none, LIGGGHTS' default) and no other
  // dimension, exactly one `fix ... couple/lb/onetoone`, and, in 2D, no `fix ... enforce2d`
  // before it; in 3D no `fix ... enforce2d` at all. Comments, '&' continuation lines and
  // quotes are understood; `include FILE` is followed (FILE relative to the current
  // directory, as LIGGGHTS opens it; one that does not exist is refused); the commands of an
  // `if` count for what must be there (a coupling fix, the dimension), not for the order. An
  // include whose name needs a variable, or inside an `if`, and `jump` to another file are
  // not followed: what must be there is then not asked (preflight says so in a warning).
  // Throws std::invalid_argument "PATH:LINE: what is wrong" (PATH alone where no line is).
  // Defined in liggghts_deck.cpp, which parses text only and needs no LIGGGHTS header.
  static void checkDeck(const std::string& path, int dimension = 2);

  // The whole pre-flight check of setup.deck with setup's variables (the constructor runs it):
  // checkDeck's (the coupling fix only where setup.coupled), and
  //  - every variable the deck reads (${NAME}, $X, v_NAME) is one lbdem sets (setup.variables,
  //    restarting, restart_file, run_dir) or one the deck defines (`variable NAME ...`);
  //  - setup.coupled: an integrator (fix nve/sphere, nve/asphere, nve, nve/limit, nve/line,
  //    nve/superquadric, multisphere, rigid), and, where setup.variables has dt_dem, a
  //    `timestep`, the last one outside any `if` equal to dt_dem where it is a number or a
  //    variable lbdem sets (dt_dem, dem.variables).
  // Throws std::invalid_argument "PATH:LINE: what is wrong". Returns warnings (one line each):
  // the case keys whose variables the deck never reads (dem.gravity: gx gy gz, dem.density:
  // rho_p, the contact material: young poisson restitution friction, the box: xmin ... zmax),
  // naming the line where the deck sets its own; what it did not follow.
  static std::vector<std::string> preflight(const LiggghtsSetup& setup);

 private:
  struct LogSink;
  void setupRun();
  void release();
  void addHeldLoadsToForces();
  void setHydrodynamicLoads3d(const std::vector<HydrodynamicLoad>& loads);

  std::string logFile_;
  std::unique_ptr<LogSink> sink_;
  std::FILE* screen_ = nullptr;  // the line-buffered stream LIGGGHTS writes its screen to
  LAMMPS_NS::LAMMPS* lmp_ = nullptr;
  LAMMPS_NS::FixLbCouplingOnetoone* fix_ = nullptr;
  bool quietRuns_ = true;
  bool needSetup_ = true;
  bool threeD_ = false;            // setup.dimension == 3
  long epoch_ = 0;                 // advanced whenever LIGGGHTS may have reordered its atoms
  mutable long listedEpoch_ = -1;  // epoch_ at the last particles()
  mutable std::size_t listedCount_ = 0;
};

}  // namespace lbdem::coupling
