// Packings and porosity control. The porosity of a bed is 1 - (disk area) / (area of the band
// from the bottom to the top of the highest disk); radii scaled by s change the solid area by
// s^2. Targets are reached within 0.5 porosity points (the issue's requirement; the control
// stops at 1e-3), for a file bed (shrinking) and a LIGGGHTS bed (shrinking, and growing with a
// DEM relaxation that pushes the overlapping disks apart).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "case_config.h"
#include "packing.h"
#include "particle_file.h"
#include "scratch_dir.h"
#include "simulation.h"

using namespace lbdem::coupling;
namespace fs = std::filesystem;

namespace {

nlohmann::json runPacking(const fs::path& dir, const std::string& text,
                          const std::vector<std::string>& set) {
  std::ofstream(dir / "case.toml") << text;
  Simulation sim(loadCase((dir / "case.toml").string(), set), MPI_COMM_SELF);
  RunOptions o;
  o.outDir = dir / "out";
  o.quiet = true;
  sim.run(o);
  std::ifstream in(o.outDir / "summary.json");
  return nlohmann::json::parse(in)["packing"];
}

const std::string source = LBDEM_SOURCE_DIR;

}  // namespace

TEST(Packing, PorosityOfAKnownBed) {
  // Two disks of radius 1 resting on the bottom of a 10 wide domain, the higher top at y = 3.
  const std::vector<Particle> bed = {{1, 2.0, 1.0, 1.0}, {2, 6.0, 2.0, 1.0}};
  EXPECT_NEAR(bedPorosity(bed, 1.0, 10.0, 20.0), 1.0 - 2.0 * M_PI / 30.0, 1e-14);
  // R_h = 0.8: the same band, 0.64 of the area.
  EXPECT_NEAR(bedPorosity(bed, 0.8, 10.0, 20.0), 1.0 - 0.64 * 2.0 * M_PI / 30.0, 1e-14);
  EXPECT_NEAR(porosityScale(0.2, 0.36), std::sqrt(0.64 / 0.8), 1e-15);
}

TEST(Packing, PorosityOfAKnownBedOfSpheres) {
  // Two spheres of radius 1 in a 10 x 10 box: one resting on the floor, one whose top at z = 4
  // sets the band; both wholly inside it.
  Particle a{1, 3.0, 3.0, 1.0}, b{2, 6.0, 6.0, 1.0};
  a.z = 1.0;
  b.z = 3.0;
  const double v = 4.0 / 3.0 * M_PI;
  EXPECT_NEAR(bedPorosity3D({a, b}, 1.0, 10.0, 10.0, 20.0, std::nullopt), 1.0 - 2.0 * v / 400.0,
              1e-14);
  // A box 3.5 deep cuts the higher sphere half a radius below its top: a cap of height 1/2, of
  // volume pi h^2 (3 r - h) / 3, is left out, over a band 3.5 high.
  const double cap = M_PI * 0.25 * (3.0 - 0.5) / 3.0;
  EXPECT_NEAR(bedPorosity3D({a, b}, 1.0, 10.0, 10.0, 3.5, std::nullopt),
              1.0 - (2.0 * v - cap) / 350.0, 1e-14);
  // Inside a cylinder of diameter 8 about the box's axis (5, 5), both spheres wholly inside it:
  // the section is pi 4^2.
  EXPECT_NEAR(bedPorosity3D({a, b}, 0.8, 10.0, 10.0, 20.0, 8.0),
              1.0 - 0.512 * 2.0 * v / (M_PI * 16.0 * 4.0), 1e-12);
  // The volume goes as s^3.
  EXPECT_NEAR(porosityScale(0.4, 0.3, 3), std::cbrt(0.7 / 0.6), 1e-15);
}

TEST(Packing, UnionPorosityCountsOverlapsOnce) {
  // A sphere of radius 1 resting on the floor of a 4 x 4 box: the band is 2 high, 32 in volume.
  Particle a{1, 2.0, 2.0, 1.0};
  a.z = 1.0;
  const double v = 4.0 / 3.0 * M_PI, band = 32.0;
  const std::array<double, 3> box{4.0, 4.0, 10.0};
  const std::array<bool, 3> walls{false, false, false};
  // Sampled every 0.02 (50 samples per radius): within 0.2 % of the exact volume.
  const double one = unionPorosity({a}, 1.0, 3, box, std::nullopt, walls, 0.02);
  EXPECT_NEAR(one, 1.0 - v / band, 2e-3 * v / band);
  EXPECT_NEAR(one, bedPorosity3D({a}, 1.0, 4.0, 4.0, 10.0, std::nullopt), 2e-3 * v / band);
  // The same sphere twice: the sum counts it twice, the union once.
  EXPECT_NEAR(bedPorosity3D({a, a}, 1.0, 4.0, 4.0, 10.0, std::nullopt), 1.0 - 2.0 * v / band,
              1e-14);
  EXPECT_DOUBLE_EQ(unionPorosity({a, a}, 1.0, 3, box, std::nullopt, walls, 0.02), one);
  // Centred on the periodic face x = 0, half of it comes in through x = 4: the whole sphere's
  // volume, as in the box; across a wall only the half inside counts.
  Particle edge = a;
  edge.x = 0.0;
  EXPECT_NEAR(unionPorosity({edge}, 1.0, 3, box, std::nullopt, {true, false, false}, 0.02), one,
              1e-12);
  EXPECT_NEAR(unionPorosity({edge}, 1.0, 3, box, std::nullopt, walls, 0.02), 1.0 - 0.5 * v / band,
              2e-3 * v / band);
  // In 2D: two disks of radius 1 overlapping by half their centres' distance of 1: the lens
  // 2 r^2 acos(d / 2r) - (d / 2) sqrt(4 r^2 - d^2) counts once, over a band 2 high in a width 6.
  const std::vector<Particle> pair = {{1, 2.5, 1.0, 1.0}, {2, 3.5, 1.0, 1.0}};
  const double lens = 2.0 * std::acos(0.5) - 0.5 * std::sqrt(3.0);
  EXPECT_NEAR(unionPorosity(pair, 1.0, 2, {6.0, 8.0, 0.0}, std::nullopt, walls, 0.005),
              1.0 - (2.0 * M_PI - lens) / 12.0, 1e-3);
  EXPECT_NEAR(bedPorosity(pair, 1.0, 6.0, 8.0), 1.0 - 2.0 * M_PI / 12.0, 1e-14);
}

TEST(Packing, SpheresGrownAtTheirCentresStayInsideTheWalls) {
  // The 15 spheres of fixed_bed3d taken as a packing, grown at their centres (relax_time = 0) to
  // a porosity of 0.3: radii x 1.5, which took 11 of them through the box's walls. Each ends
  // clear of the walls of the 8 x 8 x 16 mm box; the union's porosity, overlaps counted once,
  // is above the sum's.
  const fs::path dir = scratchDir("grown3d");
  std::string text;
  {
    std::ifstream in(source + "/cases/fixed_bed3d.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const std::string csv = source + "/cases/fixed_bed3d_particles.csv";
  const std::string key = "file = \"fixed_bed3d_particles.csv\"";
  text.replace(text.find(key), key.size(), "");
  text += "\n[packing]\nsource = \"file\"\nfile = \"" + csv + "\"\n";
  const auto p = runPacking(dir, text,
                            {"packing.target_porosity=0.3", "packing.relax_time=0",
                             "run.max_steps=2", "output.vtk=false", "output.hdf5=false"});
  EXPECT_NEAR(p["porosity_contact"].get<double>(), 0.3, 0.005);
  const std::vector<Particle> bed = readParticleFile((dir / "out" / "packing.csv").string(), 3);
  ASSERT_EQ(bed.size(), 15u);
  const double extent[3] = {0.008, 0.008, 0.016};
  for (const Particle& q : bed) {
    const double c[3] = {q.x, q.y, q.z};
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(c[a] - q.radius, -1e-15) << "particle " << q.id;
      EXPECT_LE(c[a] + q.radius, extent[a] + 1e-15) << "particle " << q.id;
    }
  }
  EXPECT_GT(
      unionPorosity(bed, 1.0, 3, {0.008, 0.008, 0.016}, std::nullopt, {false, false, false}, 1e-4),
      0.3 + 0.05);
}

TEST(Packing, FileBedIsBroughtToTheTargetPorosity) {
  const fs::path dir = scratchDir("file");
  std::string text;
  {
    std::ifstream in(source + "/cases/fixed_bed.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  // The fixed bed, taken as a packing instead of a particle file.
  const std::string csv = source + "/cases/fixed_bed_particles.csv";
  text.replace(text.find("file = \"fixed_bed_particles.csv\""),
               std::string("file = \"fixed_bed_particles.csv\"").size(), "");
  text += "\n[packing]\nsource = \"file\"\nfile = \"" + csv + "\"\n";
  const auto before = bedPorosity(readParticleFile(csv), 1.0, 0.02, 0.04);
  for (double target : {0.65, 0.8}) {
    const auto p = runPacking(dir, text,
                              {"packing.target_porosity=" + std::to_string(target),
                               "run.max_steps=2", "output.vtk=false", "output.hdf5=false"});
    std::printf("file bed: porosity %.4f -> %.4f (target %.2f), radii x %.4f\n", before,
                p["porosity_contact"].get<double>(), target, p["radius_scale"].get<double>());
    EXPECT_NEAR(p["porosity_contact"].get<double>(), target, 0.005);
    fs::remove_all(dir / "out");
  }
}

TEST(Packing, PouredBedIsBroughtToTheTargetPorosity) {
  // 24 disks of 4-6 mm poured into a 24 mm wide column by LIGGGHTS (pour_column.lmp).
  const fs::path dir = scratchDir("poured");
  const std::string text = R"(
[domain]
dx = 4e-4
width = 0.024
height = 0.06
[fluid]
nu = 1e-6
tau = 0.6
[particles]
hydraulic_radius_ratio = 0.8
[packing]
source = "liggghts"
deck = ")" + source + R"(/liggghts_inputs/pour_column.lmp"
[packing.variables]
n_particles = 24
dmin = 0.004
dmax = 0.006
seed = 7
fill_ymin = 0.005
fill_ymax = 0.055
settle_time = 0.6
[dem]
dt = 1e-5
young = 5e8
[run]
max_steps = 2
[output]
vtk = false
hdf5 = false
)";
  const auto settled = runPacking(dir, text, {});
  const double n0 = settled["porosity_contact"].get<double>();
  std::printf("poured bed: porosity %.4f of the contact radii, %.4f seen by the fluid\n", n0,
              settled["porosity_hydraulic"].get<double>());
  EXPECT_EQ(settled["particles"].get<int>(), 24);
  // A 2D pile of disks settles to 0.15-0.25 inside; the band up to the highest disk adds the
  // voids of the uneven top (a few disks high here), so 0.1-0.4.
  EXPECT_GT(n0, 0.1);
  EXPECT_LT(n0, 0.4);
  const auto pour = readParticleFile((dir / "out" / "packing.csv").string());
  fs::remove_all(dir / "out");
  // relax_time = 0: the disks grow at their centres (overlapping, as the paper alters its
  // particle sizes): every radius times the one scale, at the pour's centres but for those the
  // growth took through a wall, moved in along its normal until they touch it.
  {
    const double target = n0 - 0.04;
    const auto p = runPacking(
        dir, text, {"packing.target_porosity=" + std::to_string(target), "packing.relax_time=0"});
    const double scale = p["radius_scale"].get<double>();
    std::printf("poured bed, grown at the centres: target %.4f -> %.4f, radii x %.4f\n", target,
                p["porosity_contact"].get<double>(), scale);
    EXPECT_NEAR(p["porosity_contact"].get<double>(), target, 1e-3);  // the control's tolerance
    const auto grown = readParticleFile((dir / "out" / "packing.csv").string());
    ASSERT_EQ(grown.size(), pour.size());
    for (std::size_t k = 0; k < grown.size(); ++k) {
      const double r = scale * pour[k].radius;
      EXPECT_NEAR(grown[k].x, std::clamp(pour[k].x, r, 0.024 - r), 1e-12);
      EXPECT_NEAR(grown[k].y, std::clamp(pour[k].y, r, 0.06 - r), 1e-12);
      EXPECT_NEAR(grown[k].radius, r, 1e-12);
    }
    fs::remove_all(dir / "out");
  }
  for (double target : {n0 + 0.1, n0 - 0.04}) {
    const auto p = runPacking(dir, text, {"packing.target_porosity=" + std::to_string(target)});
    std::printf("poured bed: target %.4f -> %.4f, radii x %.4f\n", target,
                p["porosity_contact"].get<double>(), p["radius_scale"].get<double>());
    EXPECT_NEAR(p["porosity_contact"].get<double>(), target, 0.005);
    fs::remove_all(dir / "out");
  }
  fs::remove_all(dir);
}
