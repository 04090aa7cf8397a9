#include "liggghts_engine.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "liggghts_deck.h"
#include "mpi_text.h"

// LIGGGHTS 3.8.0 (Debian's libliggghts-dev). Only this file includes these.
#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "fix.h"
#include "fix_lb_coupling_onetoone.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"
#include "update.h"

// How LIGGGHTS 3.8.0 ends a run on an error (checked on this build, see the tests
// liggghts.deck_error*): Error::all(), reached by all ranks (unknown command, bad arguments,
// lost atoms, ...), prints "ERROR: ..." on rank 0's screen and log, closes them, then calls
// MPI_Finalize() and exit(1). Error::one(), reached by one rank (e.g. `fix gravity` with a zero
// direction vector, found in its init()), prints "ERROR on proc N: ..." on that rank's screen
// only and calls MPI_Abort(world, 1): the process dies with status 1 (one rank; under mpirun,
// mpirun's status is 1 too), without atexit handlers and without flushing stdio buffers, so
// a message sitting in a fully buffered screen file or pipe is lost (the plain `liggghts`
// binary with its stdout in a pipe shows nothing of it). Neither throws.
//
// Hence the screen stream LIGGGHTS gets here: a glibc cookie stream, line buffered, that hands
// every line to a LogSink at once. The sink writes the line to the log file with write(2) (rank
// 0) and copies lines starting with "ERROR" to stderr (every rank). Nothing is left in a buffer
// when MPI_Abort or exit comes, and no atexit handler is needed. LIGGGHTS' own log file is off
// (-log none) and commands are echoed to the screen (-echo screen), so the one file holds the
// echoed deck, thermo, warnings and errors, in order.

namespace lbdem::coupling {

namespace {

using detail::kCouplingStyle;
using detail::kEnforce2dStyle;

bool startsWith(const std::string& s, const char* prefix) {
  return s.compare(0, std::strlen(prefix), prefix) == 0;
}

void writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;  // best effort: a log that cannot be written must not stop the run
    }
    data += w;
    n -= std::size_t(w);
  }
}

std::string shortValue(double v) {  // for messages
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string formatValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

using detail::kRestartFileVariable;
using detail::kRestartingVariable;
using detail::kRunDirVariable;

// LIGGGHTS 3.8.0's read_restart prints "version 3 8" with printf on stdout, lbdem's own
// output. While it lives, stdout goes to fd instead (the log on rank 0, /dev/null elsewhere).
class StdoutTo {
 public:
  explicit StdoutTo(int fd) {
    std::fflush(stdout);
    if (fd < 0) fd = devNull_ = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (fd >= 0) saved_ = ::dup(STDOUT_FILENO);
    if (saved_ >= 0 && ::dup2(fd, STDOUT_FILENO) < 0) {
      ::close(saved_);
      saved_ = -1;
    }
  }
  ~StdoutTo() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, STDOUT_FILENO);
      ::close(saved_);
    }
    if (devNull_ >= 0) ::close(devNull_);
  }
  StdoutTo(const StdoutTo&) = delete;
  StdoutTo& operator=(const StdoutTo&) = delete;

 private:
  int saved_ = -1, devNull_ = -1;
};

bool validVariableName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The screen sink.

struct LiggghtsEngine::LogSink {
  int fd = -1;  // the log file (rank 0 only), -1 elsewhere
  std::string errorPrefix;
  std::string partial;  // a line not yet ended
  bool quiet = false;   // drop lines other than ERROR and WARNING from the log

  void emit(const std::string& line) {  // line ends with '\n'
    const bool error = startsWith(line, "ERROR");
    if (fd >= 0 && (!quiet || error || startsWith(line, "WARNING")))
      writeAll(fd, line.data(), line.size());
    if (error) {
      const std::string msg = errorPrefix + line;
      writeAll(STDERR_FILENO, msg.data(), msg.size());
    }
  }

  static ssize_t write(void* cookie, const char* buf, std::size_t n) {
    auto* s = static_cast<LogSink*>(cookie);
    s->partial.append(buf, n);
    std::size_t start = 0, nl;
    while ((nl = s->partial.find('\n', start)) != std::string::npos) {
      s->emit(s->partial.substr(start, nl + 1 - start));
      start = nl + 1;
    }
    s->partial.erase(0, start);
    return ssize_t(n);
  }

  static int close(void* cookie) {
    auto* s = static_cast<LogSink*>(cookie);
    if (!s->partial.empty()) s->emit(s->partial + "\n");
    s->partial.clear();
    if (s->fd >= 0) ::close(s->fd);
    s->fd = -1;
    return 0;
  }
};
// ---------------------------------------------------------------------------------------------
// The engine.

LiggghtsEngine::LiggghtsEngine(MPI_Comm comm, const LiggghtsSetup& setup)
    : logFile_(setup.logFile), quietRuns_(setup.quietRuns), threeD_(setup.dimension == 3) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const std::string runDir = setup.runDir.empty() ? std::string(".") : setup.runDir;

  // Everything LIGGGHTS would die on that can be seen beforehand, checked on rank 0 (the rank
  // that reads the deck) and thrown on all.
  std::string problem;
  if (rank == 0) {
    try {
      if (setup.dimension != 2 && setup.dimension != 3)
        throw std::invalid_argument(
            "LiggghtsSetup::dimension = " + std::to_string(setup.dimension) + ": expected 2 or 3");
      for (const auto& [name, value] : setup.variables) {
        if (!validVariableName(name))
          throw std::invalid_argument("LIGGGHTS variable '" + name +
                                      "': a name is letters, digits and '_'");
        if (name == kRestartingVariable || name == kRestartFileVariable)
          throw std::invalid_argument("LIGGGHTS variable '" + name +
                                      "': lbdem sets it itself (restarting and restart_file "
                                      "say whether the deck continues from a restart file)");
        if (name == kRunDirVariable)
          throw std::invalid_argument("LIGGGHTS variable '" + name +
                                      "': lbdem sets it itself (the run folder)");
        if (!std::isfinite(value))
          throw std::invalid_argument("LIGGGHTS variable " + name + " = " + formatValue(value) +
                                      ": not a finite number");
      }
      const detail::DeckFacts facts = detail::scanDeck(setup, true);
      if (facts.usesRunDir) {
        const std::string bad = detail::badFileWord(runDir);
        if (!bad.empty())
          throw std::invalid_argument(setup.deck + ": ${run_dir}: the run folder " + runDir +
                                      " has " + bad + " (choose another --out)");
      }
      if (!setup.restartFile.empty()) {
        checkRestartPath(setup.restartFile);
        std::ifstream restart(setup.restartFile, std::ios::binary);
        if (!restart || std::filesystem::is_directory(setup.restartFile))
          throw std::invalid_argument(setup.restartFile +
                                      ": cannot read the LIGGGHTS restart file");
      }
    } catch (const std::invalid_argument& e) {
      problem = e.what();
    }
  }
  problem = broadcast(problem, comm);  // every rank throws the same
  if (!problem.empty()) throw std::invalid_argument(problem);

  sink_ = std::make_unique<LogSink>();
  sink_->errorPrefix = "lbdem: LIGGGHTS error (see " + logFile_ + "): ";
  if (rank == 0) {
    sink_->fd = ::open(logFile_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (sink_->fd < 0)
      problem = logFile_ + ": cannot open the LIGGGHTS log: " + std::strerror(errno);
  }
  problem = broadcast(problem, comm);  // every rank throws the same
  if (!problem.empty()) throw std::runtime_error(problem);

  cookie_io_functions_t io{};
  io.write = &LogSink::write;
  io.close = &LogSink::close;
  screen_ = fopencookie(sink_.get(), "w", io);
  if (!screen_) {
    LogSink::close(sink_.get());
    throw std::runtime_error("cannot create the LIGGGHTS screen stream");
  }
  std::setvbuf(screen_, nullptr, _IOLBF, BUFSIZ);

  // -screen none and -log none: nothing is opened by LIGGGHTS; its screen is set to screen_
  // below, on every rank (LIGGGHTS writes all regular output on rank 0 only, but an
  // error->one message on whichever rank finds it).
  std::vector<std::string> args = {"lbdem-liggghts", "-screen", "none",   "-log",
                                   "none",           "-echo",   "screen", "-nocite"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  try {
    lmp_ = new LAMMPS_NS::LAMMPS(int(args.size()), argv.data(), comm);
    lmp_->screen = screen_;
    if (rank == 0) std::fprintf(screen_, "lbdem: LIGGGHTS deck %s\n", setup.deck.c_str());

    for (const auto& [name, value] : setup.variables)
      lmp_->input->one(("variable " + name + " equal " + formatValue(value)).c_str());
    const bool restarting = !setup.restartFile.empty();
    lmp_->input->one(
        (std::string("variable ") + kRestartingVariable + " equal " + (restarting ? "1" : "0"))
            .c_str());
    lmp_->input->one((std::string("variable ") + kRestartFileVariable + " string " +
                      (restarting ? setup.restartFile : std::string("none")))
                         .c_str());
    if (detail::badFileWord(runDir).empty())  // else refused above where the deck reads it
      lmp_->input->one((std::string("variable ") + kRunDirVariable + " string " + runDir).c_str());
    if (restarting) {
      const StdoutTo quiet(sink_->fd);
      lmp_->input->file(setup.deck.c_str());
    } else {
      lmp_->input->file(setup.deck.c_str());
    }

    // What checkDeck saw in the text, checked again on what LIGGGHTS made of it (the deck
    // may define fixes through if/include).
    if (lmp_->domain->dimension != setup.dimension)
      throw std::runtime_error(setup.deck + ": LIGGGHTS runs in " +
                               std::to_string(lmp_->domain->dimension) +
                               "D after the deck; the case is " + std::to_string(setup.dimension) +
                               "D (`dimension " + std::to_string(setup.dimension) + "`)");
    const LAMMPS_NS::Atom* atom = lmp_->atom;
    if (!(atom->radius_flag && atom->rmass_flag && atom->omega_flag && atom->torque_flag))
      throw std::runtime_error(setup.deck +
                               ": the atoms have no radius, mass, angular velocity "
                               "or torque: use `atom_style granular`");
    int couplingIndex = -1, enforceIndex = -1, nCoupling = 0, nIntegrators = 0;
    for (int i = 0; i < lmp_->modify->nfix; ++i) {
      const char* style = lmp_->modify->fix[i]->style;
      if (lmp_->modify->fix[i]->time_integrate) ++nIntegrators;
      if (std::strcmp(style, kCouplingStyle) == 0) {
        ++nCoupling;
        couplingIndex = i;
      } else if (std::strcmp(style, kEnforce2dStyle) == 0 && enforceIndex < 0) {
        enforceIndex = i;
      }
    }
    if (nCoupling > 1 || (setup.coupled && nCoupling != 1))
      throw std::runtime_error(setup.deck + ": " + std::to_string(nCoupling) +
                               " fixes couple/lb/onetoone after the deck, lbdem needs one");
    // What preflight checks in the text, checked on LIGGGHTS itself (if, include, expressions):
    // a coupled deck integrates, and by dem.dt.
    if (setup.coupled && nIntegrators == 0)
      throw std::invalid_argument(setup.deck +
                                  ": LIGGGHTS has no integrator after the deck (no fix "
                                  "nve/sphere or the like): no particle would move");
    for (const auto& [name, value] : setup.variables)
      if (setup.coupled && name == "dt_dem" &&
          std::abs(lmp_->update->dt - value) > 1e-12 * std::abs(value))
        throw std::invalid_argument(setup.deck + ": LIGGGHTS steps by " +
                                    shortValue(lmp_->update->dt) +
                                    " s after the deck, the case by dem.dt = " + shortValue(value) +
                                    " s: write `timestep ${dt_dem}`");
    if (threeD_ && enforceIndex >= 0)
      throw std::runtime_error(setup.deck +
                               ": LIGGGHTS has a fix enforce2d after the deck, and the case is "
                               "3D: it would zero the loads' z components; remove it");
    if (enforceIndex >= 0 && enforceIndex < couplingIndex)
      throw std::runtime_error(setup.deck +
                               ": fix enforce2d is defined before fix "
                               "couple/lb/onetoone after the deck; define the coupling fix first");
    if (couplingIndex >= 0)
      fix_ = static_cast<LAMMPS_NS::FixLbCouplingOnetoone*>(lmp_->modify->fix[couplingIndex]);

    for (const std::string& line : setup.afterDeck) lmp_->input->one(line.c_str());
    const bool quiet = quietRuns_;
    quietRuns_ = false;  // the first setup run is logged in full
    setupRun();
    quietRuns_ = quiet;
  } catch (...) {
    release();  // the destructor does not run for an object never completed
    throw;
  }
}

LiggghtsEngine::~LiggghtsEngine() { release(); }

void LiggghtsEngine::release() {
  if (lmp_) {
    // LIGGGHTS must not close (or write to) the stream it did not open.
    lmp_->screen = nullptr;
    delete lmp_;
    lmp_ = nullptr;
  }
  if (screen_) {
    std::fclose(screen_);  // flushes, then LogSink::close closes the log file
    screen_ = nullptr;
  }
  fix_ = nullptr;
}

void LiggghtsEngine::addHeldLoadsToForces() {
  if (!fix_) return;  // a pour deck without the coupling fix holds no loads
  LAMMPS_NS::Atom* atom = lmp_->atom;
  double** fd = fix_->get_force_ptr();
  double** td = fix_->get_torque_ptr();
  if (threeD_) {
    for (int i = 0; i < atom->nlocal; ++i)
      for (int k = 0; k < 3; ++k) {
        atom->f[i][k] += fd[i][k];
        atom->torque[i][k] += td[i][k];
      }
    return;
  }
  for (int i = 0; i < atom->nlocal; ++i) {
    atom->f[i][0] += fd[i][0];
    atom->f[i][1] += fd[i][1];
    atom->torque[i][2] += td[i][2];
  }
}

// A `run 0` (init and setup). The setup computes the forces, but the coupling fix has no
// setup(): its post_force() runs in the steps only, so the forces the first half step of the
// next run uses would lack the held loads. Added here by hand, which keeps the invariant the
// rest relies on: between calls, atom->f and atom->torque of the owned atoms contain the loads
// held in the fix's arrays.
void LiggghtsEngine::setupRun() {
  sink_->quiet = quietRuns_;
  lmp_->input->one("run 0 post no");
  sink_->quiet = false;
  addHeldLoadsToForces();
  needSetup_ = false;
}

std::vector<Particle> LiggghtsEngine::particles() const {
  const LAMMPS_NS::Atom* atom = lmp_->atom;
  const int nlocal = atom->nlocal;
  const int n = nlocal + atom->nghost;
  const double* r =
      (atom->contact_radius_flag && atom->contact_radius) ? atom->contact_radius : atom->radius;
  std::vector<Particle> out(std::size_t(n > 0 ? n : 0));
  for (int i = 0; i < n; ++i) {
    Particle& p = out[std::size_t(i)];
    p.id = long(atom->tag[i]);
    p.x = atom->x[i][0];
    p.y = atom->x[i][1];
    p.radius = r[i];
    p.vx = atom->v[i][0];
    p.vy = atom->v[i][1];
    p.omega = atom->omega[i][2];
    p.ghost = i >= nlocal;
    if (threeD_) {
      p.z = atom->x[i][2];
      p.vz = atom->v[i][2];
      p.omegaX = atom->omega[i][0];
      p.omegaY = atom->omega[i][1];
    }
  }
  listedEpoch_ = epoch_;
  listedCount_ = out.size();
  return out;
}

void LiggghtsEngine::setHydrodynamicLoads(const std::vector<HydrodynamicLoad>& loads) {
  if (listedEpoch_ != epoch_)
    throw std::logic_error(
        "LiggghtsEngine::setHydrodynamicLoads: the atoms may have been "
        "reordered since the last particles(); call particles() first");
  if (!fix_)
    throw std::logic_error(
        "LiggghtsEngine::setHydrodynamicLoads: the deck has no fix couple/lb/onetoone (a "
        "deck that only pours a packing)");
  LAMMPS_NS::Atom* atom = lmp_->atom;
  const int nlocal = atom->nlocal;
  const std::size_t n = std::size_t(nlocal + atom->nghost);
  if (loads.size() != listedCount_ || n != listedCount_)
    throw std::invalid_argument(
        "LiggghtsEngine::setHydrodynamicLoads: " + std::to_string(loads.size()) + " loads for " +
        std::to_string(listedCount_) + " particles");

  double** fd = fix_->get_force_ptr();
  double** td = fix_->get_torque_ptr();
  if (threeD_) {
    setHydrodynamicLoads3d(loads);
    return;
  }
  // The owned totals now in atom->f / atom->torque (see setupRun).
  std::vector<double> old(3 * std::size_t(nlocal));
  for (int i = 0; i < nlocal; ++i) {
    old[3 * i] = fd[i][0];
    old[3 * i + 1] = fd[i][1];
    old[3 * i + 2] = td[i][2];
  }
  for (std::size_t i = 0; i < n; ++i) {
    fd[i][0] = loads[i].fx;
    fd[i][1] = loads[i].fy;
    fd[i][2] = 0.0;
    td[i][0] = 0.0;
    td[i][1] = 0.0;
    td[i][2] = loads[i].torque;
  }
  fix_->comm_force_torque();  // ghosts' parts added onto their owners
  // The next run's first half step uses the forces of the last force evaluation: swap the old
  // loads in them for the new ones. The later steps get them from the fix's post_force().
  for (int i = 0; i < nlocal; ++i) {
    atom->f[i][0] += fd[i][0] - old[3 * i];
    atom->f[i][1] += fd[i][1] - old[3 * i + 1];
    atom->torque[i][2] += td[i][2] - old[3 * i + 2];
  }
}

// The 3D counterpart of setHydrodynamicLoads' second half: all three components of force and
// torque, the same bookkeeping of the owned totals held in atom->f / atom->torque.
void LiggghtsEngine::setHydrodynamicLoads3d(const std::vector<HydrodynamicLoad>& loads) {
  LAMMPS_NS::Atom* atom = lmp_->atom;
  const int nlocal = atom->nlocal;
  const std::size_t n = std::size_t(nlocal + atom->nghost);
  double** fd = fix_->get_force_ptr();
  double** td = fix_->get_torque_ptr();
  std::vector<double> old(6 * std::size_t(nlocal));
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < 3; ++k) {
      old[6 * i + k] = fd[i][k];
      old[6 * i + 3 + k] = td[i][k];
    }
  for (std::size_t i = 0; i < n; ++i) {
    const HydrodynamicLoad& l = loads[i];
    fd[i][0] = l.fx;
    fd[i][1] = l.fy;
    fd[i][2] = l.fz;
    td[i][0] = l.torqueX;
    td[i][1] = l.torqueY;
    td[i][2] = l.torque;
  }
  fix_->comm_force_torque();  // ghosts' parts added onto their owners
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < 3; ++k) {
      atom->f[i][k] += fd[i][k] - old[6 * i + k];
      atom->torque[i][k] += td[i][k] - old[6 * i + 3 + k];
    }
}

void LiggghtsEngine::advance(int steps) {
  if (steps < 0)
    throw std::invalid_argument("LiggghtsEngine::advance: " + std::to_string(steps) + " steps");
  bool ran = false;
  if (needSetup_) {
    setupRun();
    ran = true;
  }
  if (steps > 0) {
    // pre no: no init, no setup (no force recomputation, no neighbor rebuild at the start):
    // the forces of the last step (or of setupRun) carry over, as does the neighbor list;
    // Verlet decides on rebuilds every step as always (neigh_modify). post no: no statistics.
    sink_->quiet = quietRuns_;
    lmp_->input->one(("run " + std::to_string(steps) + " pre no post no").c_str());
    sink_->quiet = false;
    // The last half step updated the owned velocities only: bring the ghosts' up to date.
    lmp_->comm->forward_comm();
    ran = true;
  }
  if (ran) ++epoch_;
}

double LiggghtsEngine::timestep() const { return lmp_->update->dt; }

long long LiggghtsEngine::stepCount() const {
  return static_cast<long long>(lmp_->update->ntimestep);
}

bool LiggghtsEngine::writeRestart(const std::string& path) {
  checkRestartPath(path);
  // write_restart runs lmp->init() and the fixes' pre_exchange (the pair's contact history
  // goes from the neighbour list into the per-atom arrays that are written), then
  // exchange/borders: atoms may change rank and order, ghosts are rebuilt, atom->f is stale.
  sink_->quiet = quietRuns_;
  lmp_->input->one(("write_restart " + path).c_str());
  sink_->quiet = false;
  ++epoch_;
  // Forces and neighbour lists anew, as a run started from the file does (see the header).
  setupRun();
  return true;
}

void LiggghtsEngine::command(const std::string& line) {
  lmp_->input->one(line.c_str());
  needSetup_ = true;
  ++epoch_;
}

}  // namespace lbdem::coupling
