#pragma once
// The DEM side as lbdem's coupling loop sees it: particles to put on the lattice, hydrodynamic
// loads to hand back, DEM steps to run. Everything in SI units, per unit depth in 2D (forces
// N/m, torques N), in 3D forces in N and torques in N m. Implementations: LiggghtsEngine
// (LIGGGHTS as a library) and, for fixed or prescribed-motion beds, PrescribedEngine.

#include <array>
#include <string>
#include <vector>

namespace lbdem::coupling {

// A disk (2D) or sphere (3D). z, vz, omegaX and omegaY stay 0 in 2D.
struct Particle {
  long id = 0;                    // stable across steps and ranks
  double x = 0, y = 0;            // centre [m]
  double radius = 0;              // contact radius [m]
  double vx = 0, vy = 0;          // [m/s]
  double omega = 0;               // angular velocity about z [rad/s], counter-clockwise positive
  bool ghost = false;             // a copy of a particle owned by another rank
  double z = 0, vz = 0;           // [m], [m/s]
  double omegaX = 0, omegaY = 0;  // angular velocity about x and y [rad/s]
  long clump = -1;                // the clump (rigid body of spheres) it is part of; -1: none
};

// torque is the component about z (the only one in 2D). 3D: forces [N], torques [N m].
struct HydrodynamicLoad {
  double fx = 0, fy = 0;  // [N/m]
  double torque = 0;      // [N] (N m per m of depth)
  double fz = 0;
  double torqueX = 0, torqueY = 0;
};

class DemEngine {
 public:
  virtual ~DemEngine() = default;

  // Owned particles of this rank and the ghost copies it holds (in a stable order until the
  // next advance()).
  virtual std::vector<Particle> particles() const = 0;

  // Loads for the particles of the last particles() call, in the same order. A ghost's load
  // is added to its owner's; the total acts on every DEM step until the next call.
  virtual void setHydrodynamicLoads(const std::vector<HydrodynamicLoad>& loads) = 0;

  // Runs n DEM time steps.
  virtual void advance(int steps) = 0;

  // DEM time step [s].
  virtual double timestep() const = 0;

  // Whether every rank holds every particle (a prescribed bed), rather than LIGGGHTS' owned
  // particles and ghost copies.
  virtual bool replicated() const { return false; }

  // Whether the particles move during the run (then they are mapped and given their loads at
  // every lattice step); a fixed bed does not.
  virtual bool moves() const = 0;

  // The engine's own step counter (DEM steps since its start, or since the state it restarted
  // from was first made), recorded in checkpoints.
  virtual long long stepCount() const = 0;

  // Writes the engine's own restart file to `path` for a checkpoint (collective) and returns
  // true; false, writing nothing, where the engine has no state of its own to save (a
  // prescribed bed is a formula of the time). The run goes on as if nothing had happened: an
  // engine that must re-initialise after writing does so before returning.
  virtual bool writeRestart(const std::string& path) {
    (void)path;
    return false;
  }
};

}  // namespace lbdem::coupling
