#pragma once
// What the LiggghtsEngine tests in 2D (test_liggghts_engine.cpp) and 3D
// (test_liggghts_engine3d.cpp) share: the single particle's parameters, the ranks, a scratch
// path, the state of a particle over all ranks. LBDEM_SOURCE_DIR and LBDEM_TEST_SCRATCH come from
// the build.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "liggghts_engine.h"

using lbdem::coupling::HydrodynamicLoad;
using lbdem::coupling::LiggghtsEngine;
using lbdem::coupling::LiggghtsSetup;
using lbdem::coupling::Particle;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-5;  // [s]
constexpr double kD = 0.01;   // diameter [m]
constexpr double kR = kD / 2;
constexpr double kRho = 2500.0;  // [kg/m^3]
constexpr double kX0 = 0.05, kY0 = 0.05;

[[maybe_unused]] int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int ranks() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

std::string scratch(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = LBDEM_TEST_SCRATCH;
  fs::create_directories(dir);
  return (dir / (name + "_np" + std::to_string(ranks()))).string();
}

// The state of particle id as its owner sees it, known on every rank; owners = how many ranks
// own it (must be 1).
struct Global {
  Particle p;
  int owners = 0;
  int copies = 0;  // owned and ghost copies over all ranks
};

Global globalState(const std::vector<Particle>& ps, long id) {
  double s[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  int counts[2] = {0, 0};
  for (const auto& p : ps) {
    if (p.id != id) continue;
    ++counts[1];
    if (p.ghost) continue;
    ++counts[0];
    s[0] = p.x, s[1] = p.y, s[2] = p.radius, s[3] = p.vx, s[4] = p.vy, s[5] = p.omega;
    s[6] = p.z, s[7] = p.vz, s[8] = p.omegaX, s[9] = p.omegaY;
  }
  MPI_Allreduce(MPI_IN_PLACE, s, 10, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  Global g;
  g.p.id = id;
  g.p.x = s[0], g.p.y = s[1], g.p.radius = s[2], g.p.vx = s[3], g.p.vy = s[4], g.p.omega = s[5];
  g.p.z = s[6], g.p.vz = s[7], g.p.omegaX = s[8], g.p.omegaY = s[9];
  g.owners = counts[0];
  g.copies = counts[1];
  return g;
}

[[maybe_unused]] double rel(double got, double want) {
  return std::abs(got - want) / std::abs(want);
}

// Every ghost copy of particle id on this rank carries the owner's state g (all components).
[[maybe_unused]] void expectGhostsMatch(const std::vector<Particle>& ps, const Global& g) {
  for (const auto& p : ps) {
    if (!p.ghost || p.id != g.p.id) continue;
    EXPECT_EQ(p.x, g.p.x);
    EXPECT_EQ(p.y, g.p.y);
    EXPECT_EQ(p.z, g.p.z);
    EXPECT_EQ(p.radius, g.p.radius);
    EXPECT_EQ(p.vx, g.p.vx);
    EXPECT_EQ(p.vy, g.p.vy);
    EXPECT_EQ(p.vz, g.p.vz);
    EXPECT_EQ(p.omega, g.p.omega);
    EXPECT_EQ(p.omegaX, g.p.omegaX);
    EXPECT_EQ(p.omegaY, g.p.omegaY);
  }
}

// A free fall of `steps` DEM steps in two calls of advance() (the state carried across them);
// particle 1's state afterwards.
[[maybe_unused]] Global fallFor(LiggghtsEngine& e, int steps) {
  e.advance(steps / 2);
  e.advance(steps - steps / 2);
  return globalState(e.particles(), 1);
}

void writeFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The first lines of a 2D deck for the deck checks (line numbers in the comments).
[[maybe_unused]] const char* kDeckHead =
    "units si\n"              // 1
    "dimension 2\n"           // 2
    "atom_style granular\n";  // 3

}  // namespace
