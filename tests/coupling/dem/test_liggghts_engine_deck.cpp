// The pre-flight check of a user's own deck (LiggghtsEngine::preflight) and what the engine
// checks again once LIGGGHTS has run it: the time step against dt_dem, the case keys a deck
// ignores, the integrator, include files, variables lbdem does not set, a pour deck without
// the coupling fix, and ${run_dir}. One rank (the checks run on rank 0 and are broadcast).
#include <gtest/gtest.h>
#include <mpi.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "liggghts_engine.h"
#include "liggghts_test_support.h"

namespace {

namespace fs = std::filesystem;

const std::string kShipped = std::string(LBDEM_SOURCE_DIR) + "/liggghts_inputs/";

// What lbdem sets for a 2D case (engine_factory's deckSetup) with dem.dt = dt.
std::vector<std::pair<std::string, double>> caseVariables2d(double dt) {
  return {{"dt_dem", dt},       {"xmin", 0.0},     {"xmax", 0.1},  {"ymin", 0.0},
          {"ymax", 0.1},        {"rho_p", kRho},   {"young", 1e7}, {"poisson", 0.3},
          {"restitution", 0.9}, {"friction", 0.5}, {"gx", 0.0},    {"gy", -9.81}};
}

LiggghtsSetup setupFor(const std::string& deck, double dt = 2.5e-5) {
  LiggghtsSetup s;
  s.deck = deck;
  s.logFile = scratch(fs::path(deck).stem().string()) + ".log";
  s.variables = caseVariables2d(dt);
  s.variables.insert(s.variables.end(), {{"x0", kX0}, {"y0", kY0}, {"d", kD}});
  return s;
}

// A deck of the given text in the scratch folder.
std::string deckFile(const std::string& name, const std::string& text) {
  const std::string path = scratch(name) + ".lmp";
  writeFile(path, text);
  return path;
}

// single_disk.lmp with `from` replaced by `to` (each occurrence), as a scratch deck.
std::string shippedDiskWith(const std::string& name, const std::string& from,
                            const std::string& to) {
  std::ifstream in(kShipped + "single_disk.lmp");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return deckFile(name, text);
}

// The refusal of preflight, "" when it passes.
std::string refusal(const LiggghtsSetup& s) {
  try {
    LiggghtsEngine::preflight(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

int lineOf(const std::string& path, const std::string& start) {
  std::ifstream in(path);
  int n = 0;
  for (std::string l; std::getline(in, l);) {
    ++n;
    if (l.compare(0, start.size(), start) == 0) return n;
  }
  return 0;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

// A deck's own `timestep` that is not dem.dt would run the DEM at another pace than the fluid:
// refused, naming the line and both values. `timestep ${dt_dem}` and an earlier step of the
// deck's own (a pour before it) pass.
TEST(DeckPreflight, RefusesATimestepOtherThanDemDt) {
  const std::string deck =
      shippedDiskWith("own_timestep", "timestep        ${dt_dem}", "timestep 2e-6");
  const std::string msg = refusal(setupFor(deck, 2.5e-5));
  const std::string line = std::to_string(lineOf(deck, "timestep"));
  EXPECT_TRUE(has(msg, deck + ":" + line +
                           ": timestep 2e-6: the deck steps the DEM by 2e-06 s, "
                           "the case by dem.dt = 2.5e-05 s"))
      << msg;
  EXPECT_TRUE(has(msg, "0.08 times the fluid's time")) << msg;
  EXPECT_EQ(refusal(setupFor(kShipped + "single_disk.lmp", 2.5e-5)), "");
  EXPECT_EQ(refusal(setupFor(deck, 2e-6)), "");  // the deck's step is dem.dt
  // the last one counts
  EXPECT_EQ(refusal(setupFor(shippedDiskWith("two_timesteps", "timestep        ${dt_dem}",
                                             "timestep 1e-7\ntimestep ${dt_dem}"))),
            "");
  // a variable of the case's own (dem.variables) is compared by its value
  LiggghtsSetup s =
      setupFor(shippedDiskWith("var_timestep", "timestep        ${dt_dem}", "timestep ${my_dt}"));
  s.variables.emplace_back("my_dt", 1e-6);
  EXPECT_TRUE(has(refusal(s), "timestep ${my_dt}: the deck steps the DEM by 1e-06 s"))
      << refusal(s);
  // none at all: LIGGGHTS' default step
  const std::string none = shippedDiskWith("no_timestep", "timestep        ${dt_dem}", "");
  EXPECT_TRUE(has(refusal(setupFor(none)), "no `timestep` in the deck")) << refusal(setupFor(none));
  // a pour deck (packing.deck) steps as it likes
  s = setupFor(deck);
  s.coupled = false;
  EXPECT_EQ(refusal(s), "");
}

// What the text cannot evaluate is checked on LIGGGHTS after the deck: the constructor refuses
// (std::invalid_argument, before any coupled step).
TEST(DeckPreflight, EngineRefusesATimestepItComputed) {
  const std::string deck = shippedDiskWith("computed_timestep", "timestep        ${dt_dem}",
                                           "variable half equal 0.5*${dt_dem}\ntimestep ${half}");
  EXPECT_EQ(refusal(setupFor(deck)), "");
  try {
    LiggghtsEngine e(MPI_COMM_WORLD, setupFor(deck));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& x) {
    EXPECT_TRUE(has(x.what(),
                    "LIGGGHTS steps by 1.25e-05 s after the deck, the case by dem.dt = "
                    "2.5e-05 s"))
        << x.what();
  }
}

// A deck that reads none of a key's variables runs with its own value: one warning names the
// keys and where the deck sets its own.
TEST(DeckPreflight, WarnsOfTheCaseKeysADeckIgnores) {
  const std::string deck =
      deckFile("own_everything",
               "units si\ndimension 2\natom_style granular\n"                         // 1-3
               "region box block 0 0.1 0 0.1 -0.5 0.5 units box\ncreate_box 1 box\n"  // 4-5
               "fix m1 all property/global youngsModulus peratomtype 5e6\n"           // 6
               "timestep ${dt_dem}\n"                                                 // 7
               "fix grav all gravity 9.81 vector 0 -1 0\n"                            // 8
               "create_atoms 1 single 0.05 0.05 0 units box\n"                        // 9
               "set atom 1 diameter 0.01 density 2500\n"                              // 10
               "fix lb all couple/lb/onetoone\nfix i all nve/sphere\nfix e all enforce2d\n");
  const std::vector<std::string> w = LiggghtsEngine::preflight(setupFor(deck));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_TRUE(has(w[0], deck + ": the deck ignores these case keys")) << w[0];
  EXPECT_TRUE(has(w[0],
                  "dem.gravity: the deck sets its own gravity (line 8) and never uses "
                  "${gx}, ${gy}"))
      << w[0];
  EXPECT_TRUE(has(w[0], "dem.density: the deck sets its own particle density (line 10)")) << w[0];
  EXPECT_TRUE(has(w[0],
                  "dem.young, dem.poisson, dem.restitution, dem.friction: the deck sets "
                  "its own contact material (line 6)"))
      << w[0];
  EXPECT_TRUE(has(w[0], "domain.width, domain.height: the deck sets its own box (line 4)")) << w[0];
  // the shipped deck reads them all
  EXPECT_TRUE(LiggghtsEngine::preflight(setupFor(kShipped + "single_disk.lmp")).empty());
  // a deck that gives gx a value of its own replaces lbdem's
  const std::vector<std::string> r = LiggghtsEngine::preflight(setupFor(shippedDiskWith(
      "replaced_gravity", "variable        restarting index 0",
      "variable gx equal 0\nvariable gy equal -9.81\nvariable restarting index 0")));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(has(r[0], "dem.gravity: the deck replaces ${gx} (line ")) << r[0];
}

// A coupled deck without an integrator moves nothing: refused; other integrators pass; a pour
// deck is not asked for one.
TEST(DeckPreflight, RefusesACoupledDeckWithoutIntegrator) {
  const std::string deck =
      shippedDiskWith("no_integrator", "fix             integrate all nve/sphere", "");
  const std::string msg = refusal(setupFor(deck));
  EXPECT_TRUE(has(msg, "no integrator in the deck: LIGGGHTS would move no particle")) << msg;
  EXPECT_EQ(refusal(setupFor(shippedDiskWith("nve_limit", "integrate all nve/sphere",
                                             "integrate all nve/limit 0.001"))),
            "");
  LiggghtsSetup pour = setupFor(deck);
  pour.coupled = false;
  EXPECT_EQ(refusal(pour), "");
}

// LIGGGHTS' default dimension is 3; include files are followed (relative to the current
// directory, as LIGGGHTS opens them), so the README's driver deck passes; one that cannot be
// followed is said, not refused.
TEST(DeckPreflight, FollowsIncludeFiles) {
  // the README's "running a deck by hand": the variables, then the shipped deck
  std::string driver;
  for (const auto& [name, value] : setupFor("").variables)
    driver += "variable " + name + " index " + std::to_string(value) + "\n";
  driver += "include " + kShipped + "single_disk.lmp\n";
  const std::string path = deckFile("driver", driver);
  EXPECT_NO_THROW(LiggghtsEngine::checkDeck(path, 2));
  EXPECT_EQ(refusal(setupFor(path)), "");
  EXPECT_TRUE(LiggghtsEngine::preflight(setupFor(path)).empty());
  // what the included file refuses is named in it
  const std::string bad =
      deckFile("bad_part", "fix e all enforce2d\nfix lb all couple/lb/onetoone\n");
  const std::string outer = deckFile("outer", "units si\ndimension 2\ninclude " + bad + "\n");
  EXPECT_TRUE(
      has(refusal(setupFor(outer)), bad + ":1: fix enforce2d comes before fix couple/lb/onetoone"))
      << refusal(setupFor(outer));
  // relative to the current directory, not to the deck's folder
  const std::string rel =
      deckFile("relative", "units si\ninclude " + fs::path(bad).filename().string() + "\n");
  const std::string msg = refusal(setupFor(rel));
  EXPECT_TRUE(has(msg, rel + ":2: include " + fs::path(bad).filename().string() +
                           ": no such file in the current directory"))
      << msg;
  EXPECT_TRUE(has(msg, "name it as " + bad)) << msg;
  // a name that needs a variable: not followed, and said
  const std::string dyn = deckFile("dynamic", "units si\ninclude ${part}\n");
  std::vector<std::string> w;
  EXPECT_NO_THROW(w = LiggghtsEngine::preflight(setupFor(dyn)));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_TRUE(has(w[0], "does not follow " + dyn + ":2: include ${part}")) << w[0];
  // 3D: no `dimension` line needed
  LiggghtsSetup s3 = setupFor(deckFile("no_dimension_3d",
                                       "units si\ntimestep ${dt_dem}\n"
                                       "fix lb all couple/lb/onetoone\nfix i all nve/sphere\n"));
  s3.dimension = 3;
  EXPECT_EQ(refusal(s3), "");
}

// A variable that neither lbdem nor the deck defines would end LIGGGHTS with MPI_Abort: named,
// with the key that sets it.
TEST(DeckPreflight, NamesAVariableNobodySets) {
  const std::string deck = shippedDiskWith("foo", "${x0}", "${foo}");
  std::string msg = refusal(setupFor(deck));
  EXPECT_TRUE(has(msg, deck + ":")) << msg;
  EXPECT_TRUE(has(msg,
                  ": ${foo}: no such variable: lbdem does not set it and the deck does not "
                  "define it"))
      << msg;
  EXPECT_TRUE(has(msg, "set it in the case file as dem.variables.foo = VALUE")) << msg;
  LiggghtsSetup s = setupFor(deck);
  s.coupled = false;
  EXPECT_TRUE(has(refusal(s), "packing.variables.foo")) << refusal(s);
  s = setupFor(deck);
  s.variables.emplace_back("foo", 0.05);
  EXPECT_EQ(refusal(s), "");
  // in an expression, and a 3D variable in a 2D case
  msg = refusal(setupFor(shippedDiskWith("v_bar", "${d}", "$(2*v_bar)")));
  EXPECT_TRUE(has(msg, "${bar}: no such variable")) << msg;
  msg = refusal(setupFor(shippedDiskWith("gz2d", "${gy}", "${gz}")));
  EXPECT_TRUE(has(msg, "${gz}: lbdem sets gz for 3D cases only")) << msg;
}

// A deck that only pours a packing needs no coupling fix; the engine runs it and holds no loads.
TEST(DeckPreflight, PourDeckWithoutCouplingFix) {
  const std::string deck =
      shippedDiskWith("pour_only", "fix             lb all couple/lb/onetoone", "");
  LiggghtsSetup s = setupFor(deck);
  EXPECT_TRUE(has(refusal(s), "no `fix ID all couple/lb/onetoone`")) << refusal(s);
  s.coupled = false;
  EXPECT_EQ(refusal(s), "");
  LiggghtsEngine e(MPI_COMM_WORLD, s);
  e.advance(10);
  const auto ps = e.particles();
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_LT(ps[0].vy, 0.0);  // it falls
  EXPECT_THROW(e.setHydrodynamicLoads(std::vector<HydrodynamicLoad>(1)), std::logic_error);
}

// ${run_dir}: the run folder, where the deck's dumps go; a folder LIGGGHTS cannot name is
// refused where the deck reads it.
TEST(DeckPreflight, RunDirVariable) {
  const fs::path dir = fs::path(scratch("run_dir_case"));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string deck =
      shippedDiskWith("run_dir", "thermo          1000",
                      "thermo 1000\nwrite_dump all custom ${run_dir}/disk.dump id x y");
  LiggghtsSetup s = setupFor(deck);
  s.runDir = dir.string();
  { LiggghtsEngine e(MPI_COMM_WORLD, s); }
  EXPECT_TRUE(fs::exists(dir / "disk.dump"));
  s.runDir = (dir / "a b").string();
  try {
    LiggghtsEngine e(MPI_COMM_WORLD, s);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& x) {
    EXPECT_TRUE(has(x.what(), "${run_dir}: the run folder")) << x.what();
  }
  // a deck that does not read it runs in such a folder as before
  s.deck = kShipped + "single_disk.lmp";
  EXPECT_NO_THROW(LiggghtsEngine(MPI_COMM_WORLD, s));
}

// A deck that is no regular file (a device, which would be read without end) is refused.
TEST(DeckPreflight, RefusesADeviceAsDeck) {
  const std::string msg = refusal(setupFor("/dev/zero"));
  EXPECT_TRUE(has(msg, "/dev/zero: cannot read the LIGGGHTS deck: not a regular file")) << msg;
  const std::string inc = deckFile("includes_zero", "units si\ninclude /dev/zero\n");
  EXPECT_TRUE(has(refusal(setupFor(inc)), "/dev/zero: cannot read the included file"))
      << refusal(setupFor(inc));
}
