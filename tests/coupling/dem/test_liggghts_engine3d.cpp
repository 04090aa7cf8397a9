// LiggghtsEngine in 3D on liggghts_inputs/single_sphere.lmp: a sphere's mass 4/3 pi r^3 rho and
// inertia 2/5 m r^2, all three components of the held loads, free fall, what particles() reports;
// the 3D deck check; the pour into the paper's 60 mm column (pour_cylinder3d.lmp). Runs on 1 and 2
// ranks (the sphere sits on the 2-rank cut, so on 2 ranks one rank owns it and the other holds a
// ghost copy).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "liggghts_engine.h"
#include "liggghts_test_support.h"

namespace {

constexpr double kZ0 = 0.05;

LiggghtsSetup sphereSetup(const std::string& name, double gx, double gy, double gz) {
  LiggghtsSetup s;
  s.deck = std::string(LBDEM_SOURCE_DIR) + "/liggghts_inputs/single_sphere.lmp";
  s.logFile = scratch(name) + ".log";
  s.dimension = 3;
  s.variables = {{"dt_dem", kDt},  {"rho_p", kRho},      {"xmin", 0.0},
                 {"xmax", 0.1},    {"ymin", 0.0},        {"ymax", 0.1},
                 {"zmin", 0.0},    {"zmax", 0.1},        {"young", 1e7},
                 {"poisson", 0.3}, {"restitution", 0.9}, {"friction", 0.5},
                 {"x0", kX0},      {"y0", kY0},          {"z0", kZ0},
                 {"d", kD},        {"gx", gx},           {"gy", gy},
                 {"gz", gz}};
  return s;
}

// Loads that give particle id the total load `total`, spread evenly over all its copies.
void setLoad3d(LiggghtsEngine& e, long id, const HydrodynamicLoad& total) {
  const auto ps = e.particles();
  const int copies = globalState(ps, id).copies;
  ASSERT_GT(copies, 0);
  std::vector<HydrodynamicLoad> loads(ps.size());
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if (ps[k].id != id) continue;
    HydrodynamicLoad& l = loads[k];
    l.fx = total.fx / copies, l.fy = total.fy / copies, l.fz = total.fz / copies;
    l.torqueX = total.torqueX / copies, l.torqueY = total.torqueY / copies;
    l.torque = total.torque / copies;
  }
  e.setHydrodynamicLoads(loads);
}

HydrodynamicLoad load3d(double fx, double fy, double fz, double tx, double ty, double tz) {
  HydrodynamicLoad l;
  l.fx = fx, l.fy = fy, l.fz = fz, l.torqueX = tx, l.torqueY = ty, l.torque = tz;
  return l;
}

}  // namespace

// Guarding test of LIGGGHTS' 3D conventions and of the held load in all six components. As in
// 2D, velocity Verlet with a constant force is exact: after N steps v = F t / m, omega = T t / I
// and x - x0 = F t^2 / (2m), t = N dt, with m = 4/3 pi R^3 rho (a sphere, kg) and
// I = 2/5 m R^2; a sphere's inertia is isotropic, so nve/sphere has no gyroscopic term and each
// omega component grows alone. Tolerances: v and omega are N = 1000 equal increments, each
// rounded to half an ulp (2000 half kicks: some 1e-13 relative) plus the few ulps by which
// LIGGGHTS' m and I differ from the formula: 1e-11 relative. The displacement 3.8e-6 m is the
// difference of two coordinates near 0.05 m, each step rounded to 7e-18 m: 1e-7 relative.
TEST(LiggghtsEngine3d, ConventionsAndHeldLoad) {
  LiggghtsEngine e(MPI_COMM_WORLD, sphereSetup("conventions3d", 0.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(e.timestep(), kDt);
  const double F[3] = {1e-4, -2e-4, 3e-4};  // [N]
  const double T[3] = {1e-7, -2e-7, 3e-7};  // [N m]
  const int N = 1000;
  const double m = kRho * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double I = 0.4 * m * kR * kR;
  const double t = N * kDt;
  const double x0[3] = {kX0, kY0, kZ0};

  setLoad3d(e, 1, load3d(F[0], F[1], F[2], T[0], T[1], T[2]));
  e.advance(N);
  Global g = globalState(e.particles(), 1);
  ASSERT_EQ(g.owners, 1);
  const double v[3] = {g.p.vx, g.p.vy, g.p.vz};
  const double w[3] = {g.p.omegaX, g.p.omegaY, g.p.omega};
  const double x[3] = {g.p.x, g.p.y, g.p.z};
  for (int k = 0; k < 3; ++k) {
    const double dv = F[k] * t / m, dw = T[k] * t / I, dx = 0.5 * F[k] * t * t / m;
    if (rank() == 0)
      std::printf(
          "  3D conventions, axis %c, after %d steps (t = %g s): v = %.17g (F t/m = %.17g, "
          "rel %.2e)\n  omega = %.17g (T t/I = %.17g, rel %.2e)\n  x - x0 = %.17g (F t^2/2m "
          "= %.17g, rel %.2e)\n",
          "xyz"[k], N, t, v[k], dv, rel(v[k], dv), w[k], dw, rel(w[k], dw), x[k] - x0[k], dx,
          rel(x[k] - x0[k], dx));
    EXPECT_LT(rel(v[k], dv), 1e-11) << "axis " << k;
    EXPECT_LT(rel(w[k], dw), 1e-11) << "axis " << k;
    EXPECT_LT(rel(x[k] - x0[k], dx), 1e-7) << "axis " << k;
  }

  // Held over every step of the next advance() without a new call: twice the gain; then the
  // opposite load takes exactly one gain off again (none of the old load lingers), and no load
  // keeps what is left.
  e.advance(N);
  g = globalState(e.particles(), 1);
  EXPECT_LT(rel(g.p.vz, 2 * F[2] * t / m), 1e-11);
  EXPECT_LT(rel(g.p.omegaX, 2 * T[0] * t / I), 1e-11);
  EXPECT_LT(rel(g.p.omegaY, 2 * T[1] * t / I), 1e-11);
  setLoad3d(e, 1, load3d(-F[0], -F[1], -F[2], -T[0], -T[1], -T[2]));
  e.advance(N);
  setLoad3d(e, 1, load3d(0, 0, 0, 0, 0, 0));
  e.advance(N);
  g = globalState(e.particles(), 1);
  const double v2[3] = {g.p.vx, g.p.vy, g.p.vz};
  const double w2[3] = {g.p.omegaX, g.p.omegaY, g.p.omega};
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(rel(v2[k], F[k] * t / m), 1e-11) << "axis " << k;
    EXPECT_LT(rel(w2[k], T[k] * t / I), 1e-11) << "axis " << k;
  }
}

TEST(LiggghtsEngine3d, ParticlesReportsTheSphere) {
  LiggghtsEngine e(MPI_COMM_WORLD, sphereSetup("particles3d", 0.0, 0.0, 0.0));
  std::vector<Particle> ps = e.particles();
  Global g = globalState(ps, 1);
  EXPECT_EQ(g.owners, 1);
  EXPECT_EQ(g.p.x, kX0);
  EXPECT_EQ(g.p.y, kY0);
  EXPECT_EQ(g.p.z, kZ0);
  EXPECT_DOUBLE_EQ(g.p.radius, kR);

  e.command("set atom 1 vx 0.1 vy -0.2 vz 0.3 omegax 1 omegay -2 omegaz 3");
  e.advance(10);
  ps = e.particles();
  g = globalState(ps, 1);
  ASSERT_EQ(g.owners, 1);
  EXPECT_NEAR(g.p.vx, 0.1, 1e-15);
  EXPECT_NEAR(g.p.vy, -0.2, 1e-15);
  EXPECT_NEAR(g.p.vz, 0.3, 1e-15);
  EXPECT_NEAR(g.p.omegaX, 1.0, 1e-15);
  EXPECT_NEAR(g.p.omegaY, -2.0, 1e-15);
  EXPECT_NEAR(g.p.omega, 3.0, 1e-15);
  EXPECT_NEAR(g.p.z, kZ0 + 10 * kDt * 0.3, 1e-15);
  expectGhostsMatch(ps, g);  // ghost copies up to date, z components included
}

TEST(LiggghtsEngine3d, FreeFall) {
  const double gz = -9.81;
  LiggghtsEngine e(MPI_COMM_WORLD, sphereSetup("free_fall3d", 0.0, 0.0, gz));
  const int N = 1000;
  const double t = N * kDt;
  const Global g = fallFor(e, N);
  ASSERT_EQ(g.owners, 1);
  if (rank() == 0)
    std::printf(
        "  3D free fall after %d steps: vz = %.17g (g t = %.17g, rel %.2e), z - z0 = "
        "%.17g (g t^2/2 = %.17g, rel %.2e)\n",
        N, g.p.vz, gz * t, rel(g.p.vz, gz * t), g.p.z - kZ0, 0.5 * gz * t * t,
        rel(g.p.z - kZ0, 0.5 * gz * t * t));
  EXPECT_LT(rel(g.p.vz, gz * t), 1e-11);                // as in ConventionsAndHeldLoad
  EXPECT_LT(rel(g.p.z - kZ0, 0.5 * gz * t * t), 1e-9);  // 4.9e-4 m, coordinates near 0.05 m
  EXPECT_EQ(g.p.vx, 0.0);
  EXPECT_EQ(g.p.vy, 0.0);
  EXPECT_EQ(g.p.x, kX0);
  EXPECT_EQ(g.p.y, kY0);
  EXPECT_EQ(g.p.omega, 0.0);
  EXPECT_EQ(g.p.omegaX, 0.0);
  EXPECT_EQ(g.p.omegaY, 0.0);
}

namespace {

std::string checkMessage3d(const std::string& name, const std::string& text, int dimension) {
  const std::string path = scratch(name) + "_r" + std::to_string(rank()) + ".lmp";
  writeFile(path, text);
  try {
    LiggghtsEngine::checkDeck(path, dimension);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string shippedDeck(const char* name) {
  return std::string(LBDEM_SOURCE_DIR) + "/liggghts_inputs/" + name;
}

}  // namespace

TEST(LiggghtsEngineCheckDeck, AcceptsTheShippedThreeDDecks) {
  for (const char* deck : {"single_sphere.lmp", "pour_box3d.lmp", "pour_cylinder3d.lmp"}) {
    EXPECT_NO_THROW(LiggghtsEngine::checkDeck(shippedDeck(deck), 3)) << deck;
    // ... and refuses them for a 2D case
    EXPECT_THROW(LiggghtsEngine::checkDeck(shippedDeck(deck), 2), std::invalid_argument) << deck;
  }
  for (const char* deck : {"single_disk.lmp", "pour_column.lmp", "pour_column_hooke.lmp"})
    EXPECT_THROW(LiggghtsEngine::checkDeck(shippedDeck(deck), 3), std::invalid_argument) << deck;
  EXPECT_EQ(checkMessage3d("ok3d",
                           "units si\ndimension 3\natom_style granular\n"
                           "fix lb all couple/lb/onetoone\n# fix e2d all enforce2d\n",
                           3),
            "");
}

TEST(LiggghtsEngineCheckDeck, RefusesEnforce2dInThreeD) {
  const std::string msg = checkMessage3d("enforce3d",
                                         "units si\n"                       // 1
                                         "dimension 3\n"                    // 2
                                         "fix lb all couple/lb/onetoone\n"  // 3
                                         "fix integr all nve/sphere\n"      // 4
                                         "fix e2d all enforce2d\n",         // 5
                                         3);
  EXPECT_NE(msg.find("enforce3d_np"), std::string::npos) << msg;
  EXPECT_NE(msg.find(".lmp:5: fix enforce2d in a 3D deck"), std::string::npos) << msg;
  // also before the coupling fix: the same refusal, not the 2D ordering rule
  const std::string first = checkMessage3d("enforce3d_first",
                                           "units si\ndimension 3\nfix e2d all enforce2d\n"
                                           "fix lb all couple/lb/onetoone\n",
                                           3);
  EXPECT_NE(first.find(".lmp:3: fix enforce2d in a 3D deck"), std::string::npos) << first;
}

TEST(LiggghtsEngineCheckDeck, RefusesTheOtherDimension) {
  // a 2D deck for a 3D case: the dimension is named, not its enforce2d
  std::string msg = checkMessage3d(
      "two_d_for_3d",
      std::string(kDeckHead) + "fix lb all couple/lb/onetoone\nfix e2d all enforce2d\n", 3);
  EXPECT_NE(msg.find(".lmp:2: dimension 2: the case is 3D (domain.dimension = 3), the deck "
                     "needs `dimension 3`"),
            std::string::npos)
      << msg;
  // a 3D deck for a 2D case
  msg =
      checkMessage3d("three_d_for_2d", "units si\ndimension 3\nfix lb all couple/lb/onetoone\n", 2);
  EXPECT_NE(msg.find(".lmp:2: dimension 3: the case is 2D (domain.dimension = 2), the deck "
                     "needs `dimension 2` (a 3D deck needs a 3D case)"),
            std::string::npos)
      << msg;
  // LIGGGHTS' default dimension is 3: a 3D deck needs no `dimension` line
  msg = checkMessage3d("no_dimension3d", "units si\nfix lb all couple/lb/onetoone\n", 3);
  EXPECT_EQ(msg, "");
  msg = checkMessage3d("no_coupling3d", "units si\ndimension 3\nfix i all nve/sphere\n", 3);
  EXPECT_NE(msg.find(".lmp:3: no `fix ID all couple/lb/onetoone`"), std::string::npos) << msg;
  msg = checkMessage3d("two_couplings3d",
                       "dimension 3\nfix lb all couple/lb/onetoone\n"
                       "fix lb2 all couple/lb/onetoone\n",
                       3);
  EXPECT_NE(msg.find(".lmp:3: a second fix couple/lb/onetoone (the first is on line 2)"),
            std::string::npos)
      << msg;
  EXPECT_THROW(LiggghtsEngine::checkDeck(shippedDeck("single_sphere.lmp"), 4),
               std::invalid_argument);
  // the constructor: the 3D deck for a 2D case never reaches LIGGGHTS
  LiggghtsSetup s = sphereSetup("refused3d", 0.0, 0.0, 0.0);
  s.dimension = 2;
  EXPECT_THROW(LiggghtsEngine(MPI_COMM_WORLD, s), std::invalid_argument);
}

// The paper's column in 3D: n spheres of 8-12 mm poured into a 60 mm cylinder and settled
// (pour_cylinder3d.lmp, 1 s of DEM after the fall; the bed differs with the number of ranks,
// since insert/pack draws per rank). Every bead must end inside the cylinder and above the
// floor, to within the Hertz overlap of a contact under the weight of the bed: with young
// 5e6 Pa (LIGGGHTS' least) the deepest measured are 0.07-0.11 mm on 1 and 2 ranks; allowed
// 0.05 dmin = 0.4 mm. At rest: the kinetic energy (translation and rotation, m = 4/3 pi r^3
// rho, I = 2/5 m r^2) below 1e-5 of N m g d_mean, the energy of the whole bed moving at
// 1.4 mm/s (against some 2 m/s in the pour; measured 6e-8 on 1 rank, 1.4e-6 on 2), and no
// bead faster than 1e-2 m/s.
TEST(LiggghtsEngine3d, PourCylinder60mm) {
  const int n = 150;
  const double R = 0.03, cx = 0.03, cy = 0.03, dmin = 0.008, dmax = 0.012, g = 9.81;
  LiggghtsSetup s;
  s.deck = shippedDeck("pour_cylinder3d.lmp");
  s.logFile = scratch("pour_cylinder3d") + ".log";
  s.dimension = 3;
  s.variables = {
      {"dt_dem", 2.5e-5}, {"xmin", 0.0},       {"xmax", 0.06},       {"ymin", 0.0},
      {"ymax", 0.06},     {"zmin", 0.0},       {"zmax", 0.3},        {"rho_p", kRho},
      {"young", 5e6},     {"poisson", 0.45},   {"restitution", 0.3}, {"friction", 0.3},
      {"gx", 0.0},        {"gy", 0.0},         {"gz", -g},           {"cyl_r", R},
      {"cyl_cx", cx},     {"cyl_cy", cy},      {"n_particles", n},   {"dmin", dmin},
      {"dmax", dmax},     {"fill_zmin", 0.01}, {"fill_zmax", 0.29},  {"settle_time", 1.0}};
  const auto start = MPI_Wtime();
  LiggghtsEngine e(MPI_COMM_WORLD, s);
  const double seconds = MPI_Wtime() - start;
  long count = 0;
  double worstWall = -1e300, worstFloor = -1e300, ke = 0, vmax = 0, top = 0, mass = 0;
  for (const auto& p : e.particles()) {
    if (p.ghost) continue;
    ++count;
    const double rxy = std::hypot(p.x - cx, p.y - cy);
    worstWall = std::max(worstWall, rxy + p.radius - R);
    worstFloor = std::max(worstFloor, p.radius - p.z);
    const double m = kRho * 4.0 / 3.0 * kPi * p.radius * p.radius * p.radius;
    const double I = 0.4 * m * p.radius * p.radius;
    const double v2 = p.vx * p.vx + p.vy * p.vy + p.vz * p.vz;
    ke += 0.5 * m * v2 + 0.5 * I * (p.omegaX * p.omegaX + p.omegaY * p.omegaY + p.omega * p.omega);
    vmax = std::max(vmax, std::sqrt(v2));
    top = std::max(top, p.z + p.radius);
    mass += m;
  }
  MPI_Allreduce(MPI_IN_PLACE, &count, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  double mx[4] = {worstWall, worstFloor, vmax, top};
  MPI_Allreduce(MPI_IN_PLACE, mx, 4, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  double sums[2] = {ke, mass};
  MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  const double scale = sums[1] * g * 0.5 * (dmin + dmax);
  if (rank() == 0)
    std::printf(
        "  60 mm column: %ld beads poured and settled in %.1f s (wall); deepest into the "
        "cylinder wall %.3g m, into the floor %.3g m; top of the bed %.4f m; kinetic energy "
        "%.3g J = %.3g of N m g d; largest speed %.3g m/s\n",
        count, seconds, mx[0], mx[1], mx[3], sums[0], sums[0] / scale, mx[2]);
  EXPECT_EQ(count, n);
  EXPECT_LE(mx[0], 0.05 * dmin);
  EXPECT_LE(mx[1], 0.05 * dmin);
  EXPECT_LT(sums[0], 1e-5 * scale);
  EXPECT_LT(mx[2], 1e-2);
}
