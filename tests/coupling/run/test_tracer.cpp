// The tracer test through the whole driver (coupling/run/tracer_test.h): a pulse through a plane
// channel between walls 2 mm apart, driven by a pressure drop, SI units end to end. With the
// channel 3.0 Taylor times h^2 / D long in residence time, the ADE fitted to its breakthrough
// has the Taylor-Aris dispersion D (1 + Pe_h^2 / 210), Pe_h = U h / D; the solute leaves whole;
// the mean residence time is the hydraulic one, pore volume / flow rate, less about 1 / Pe_L of
// it (the inlet holds a concentration, not a flux: docs/verification.md). In 3D the same through
// a pipe (cases/pipe3d_tracer.toml): D (1 + Pe^2 / 48), Pe = U R / D.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "case_config.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

const char* const kChannel = R"(
[domain]
dx = 1.0e-4
width = 0.02
height = 0.002
[fluid]
rho = 1000.0
nu = 1.0e-6
tau = 0.8
collision = "trt"
[boundary.left]
type = "pressure"
pressure = 0.002
[boundary.right]
type = "pressure"
pressure = 0.0
[boundary.bottom]
type = "wall"
[boundary.top]
type = "wall"
[run]
end_time = 20.0
steady_tolerance = 1e-7
[tracer]
side = "left"
diffusivity = 2e-8
pulse_duration = 0.5
[output]
vtk = false
hdf5 = false
)";

// A case run quietly on this rank alone into `out`.
RunResult runSerial(const CaseConfig& config, const fs::path& out) {
  Simulation sim(config, MPI_COMM_SELF);
  RunOptions o;
  o.outDir = out;
  o.quiet = true;
  return sim.run(o);
}

// The case text run in its own scratch folder (serial), its output in <folder>/out.
RunResult runChannel(const std::string& name, const std::string& text, fs::path* out = nullptr) {
  const fs::path dir = scratchDir(name);
  if (out) *out = dir / "out";
  std::ofstream(dir / "channel.toml") << text;
  return runSerial(loadCase((dir / "channel.toml").string()), dir / "out");
}

bool serial() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size == 1;
}

TEST(TracerTest, PulseThroughAChannelDispersesAsTaylorAndAris) {
  if (!serial()) GTEST_SKIP() << "serial test";
  fs::path out;
  const RunResult r = runChannel("tracer_channel", kChannel, &out);
  ASSERT_TRUE(r.converged);
  ASSERT_TRUE(r.tracer.has_value());
  const TracerResult& t = *r.tracer;
  EXPECT_TRUE(fs::is_regular_file(out / "breakthrough.csv"));

  const double h = 0.002, D = 2e-8;
  const double U = t.flowRate / h;  // mean speed [m/s]
  const double pe = U * h / D, taylor = D * (1.0 + pe * pe / 210.0);
  std::printf(
      "U %.4g m/s, Pe_h %.3f: D_L %.4g m^2/s (Taylor-Aris %.4g), Pe_L %.1f; mean / "
      "hydraulic %.4f; recovered %.6f\n",
      U, pe, t.dispersion, taylor, t.advectionDispersion.peclet, t.moments.mean / t.hydraulicTime,
      t.recovered);
  EXPECT_TRUE(t.advectionDispersion.converged);
  // The first Taylor time of the residence disperses less, the fit sees a little of the inlet:
  // a few percent.
  EXPECT_NEAR(t.dispersion / taylor, 1.0, 0.03);
  EXPECT_NEAR(t.recovered, 1.0, 1e-3);  // three residence times: the tail is below 1e-6
  EXPECT_NEAR(t.moments.mean / t.hydraulicTime, 1.0, 2.0 / t.advectionDispersion.peclet);
  EXPECT_LT(t.advectionDispersion.residual, 1e-2);
}

// Taylor-Aris in a pipe: the D3Q7 lattice inside the column's wall (the solute's pore space the
// nodes below eps 1/2, a staircase of the wall's partially saturated cells).
TEST(TracerTest, PulseThroughAPipeDispersesAsTaylorAndAris) {
  if (!serial()) GTEST_SKIP() << "serial test";
  CaseConfig config = loadCase(LBDEM_SOURCE_DIR "/cases/pipe3d_tracer.toml");
  config.output.vtk = config.output.hdf5 = false;
  const RunResult r = runSerial(config, scratchDir("tracer_pipe") / "out");
  ASSERT_TRUE(r.converged);
  ASSERT_TRUE(r.tracer.has_value());
  const TracerResult& t = *r.tracer;
  const double radius = 0.008, D = 2e-8;
  const double U = t.flowRate / (M_PI * radius * radius);
  const double pe = U * radius / D, taylor = D * (1.0 + pe * pe / 48.0);
  std::printf(
      "U %.4g m/s, Pe %.3f: D_L %.4g m^2/s (Taylor-Aris %.4g, %+.2f %%), Pe_L %.1f; mean / "
      "hydraulic %.4f (of the solute's pore space %.4f); recovered %.7f\n",
      U, pe, t.dispersion, taylor, 100.0 * (t.dispersion / taylor - 1.0),
      t.advectionDispersion.peclet, t.moments.mean / t.hydraulicTime,
      t.moments.mean * t.poreVolume / (t.solutePoreVolume * t.hydraulicTime), t.recovered);
  EXPECT_NEAR(pe, 4.05, 0.05);  // the case is what it says
  EXPECT_TRUE(t.advectionDispersion.converged);
  // As in the channel: 3.1 Taylor times of residence, a few percent.
  EXPECT_NEAR(t.dispersion / taylor, 1.0, 0.03);
  EXPECT_NEAR(t.recovered, 1.0, 1e-3);
  // The staircase holds 208 nodes per layer where the wall leaves 201.06 of pore space.
  EXPECT_NEAR(t.solutePoreVolume / t.poreVolume, 208.0 / (M_PI * 64.0), 1e-12);
  const double solute = t.hydraulicTime * t.solutePoreVolume / t.poreVolume;
  EXPECT_NEAR(t.moments.mean / solute, 1.0, 2.0 / t.advectionDispersion.peclet);
  EXPECT_LT(t.advectionDispersion.residual, 1e-2);
}

// The default tracer step, in which the fastest pore speed crosses 0.1 node, against half of it
// through the fixed bed (cases/fixed_bed.toml, grid Peclet 5.5): the breakthrough's mean
// residence time, variance, ADE Peclet number and mobile fraction within 0.1 %, the recovery
// within 1e-6 (the column, grid Peclet 8: 0.02 % in the mean; at 0.4 node per step 0.3 %).
TEST(TracerTest, DefaultStepGivesTheBreakthroughOfHalfTheStep) {
  if (!serial()) GTEST_SKIP() << "serial test";
  const std::vector<std::string> keys = {"tracer.side=top", "tracer.diffusivity=1e-8",
                                         "output.vtk=false", "output.hdf5=false"};
  const CaseConfig config = loadCase(LBDEM_SOURCE_DIR "/cases/fixed_bed.toml", keys);
  const RunResult a = runSerial(config, scratchDir("tracer_step") / "out");
  ASSERT_TRUE(a.tracer.has_value());
  std::vector<std::string> half = keys;
  char step[64];
  std::snprintf(step, sizeof step, "tracer.time_step=%.17g", 0.5 * a.tracer->timeStep);
  half.push_back(step);
  const RunResult b = runSerial(loadCase(LBDEM_SOURCE_DIR "/cases/fixed_bed.toml", half),
                                scratchDir("tracer_half_step") / "out");
  ASSERT_TRUE(b.tracer.has_value());
  const TracerResult &s = *a.tracer, &h = *b.tracer;
  std::printf(
      "steps of %.5g s and %.5g s: mean residence time %.6g / %.6g s, variance %.6g / %.6g s^2, "
      "ADE Pe %.6g / %.6g, mobile fraction %.6g / %.6g\n",
      s.timeStep, h.timeStep, s.moments.mean, h.moments.mean, s.moments.variance,
      h.moments.variance, s.advectionDispersion.peclet, h.advectionDispersion.peclet,
      s.mobileImmobile.mobileFraction, h.mobileImmobile.mobileFraction);
  EXPECT_NEAR(h.timeStep / s.timeStep, 0.5, 1e-6);
  EXPECT_NEAR(s.moments.mean / h.moments.mean, 1.0, 1e-3);
  EXPECT_NEAR(s.moments.variance / h.moments.variance, 1.0, 1e-3);
  EXPECT_NEAR(s.advectionDispersion.peclet / h.advectionDispersion.peclet, 1.0, 1e-3);
  EXPECT_NEAR(s.mobileImmobile.mobileFraction / h.mobileImmobile.mobileFraction, 1.0, 1e-3);
  EXPECT_NEAR(s.recovered, h.recovered, 1e-6);
  EXPECT_GT(s.recovered, 0.99);  // the whole curve
}

// A diffusivity the lattice does not resolve is refused, naming the key and the limit.
TEST(TracerTest, RefusesADiffusivityTheLatticeCannotResolve) {
  if (!serial()) GTEST_SKIP() << "serial test";
  std::string text = kChannel;
  text.replace(text.find("diffusivity = 2e-8"), 18, "diffusivity = 1e-10");
  try {
    runChannel("tracer_refused", text);
    FAIL() << "not refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "tracer.diffusivity");
    EXPECT_NE(std::string(e.what()).find("grid Peclet number"), std::string::npos) << e.what();
  }
}

}  // namespace
