// lbdem: the command-line driver.
//   lbdem run CASE.toml [--set section.key=value ...] [--out DIR] [--overwrite]
//   lbdem check CASE.toml [--set ...] [--print]
// Exit status: 0 success, 2 invalid input (the message names file, key and reason),
// 1 failure during the run.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <mpi.h>

#include "case_config.h"
#include "simulation.h"

namespace {

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

void printError(const std::string& message) {
  if (rank() == 0) {
    fmt::print(stderr, "lbdem: error: {}\n", message);
    std::fflush(stderr);
  }
}

int runMain(int argc, char** argv) {
  using namespace lbdem::coupling;
  CLI::App app{"lbdem: coupled DEM-LBM simulation of saturated flow through particle beds"};
  app.require_subcommand(1);
  std::string casePath;
  std::vector<std::string> overrides;
  std::string outDir;
  bool overwrite = false, quiet = false, print = false;

  CLI::App* run = app.add_subcommand("run", "run a case");
  run->add_option("case", casePath, "case file (TOML)")->required();
  run->add_option("--set", overrides, "override a case key: section.key=value")->take_all();
  run->add_option("--out", outDir, "output folder (default: runs/<case name>)");
  run->add_flag("--overwrite", overwrite, "replace an earlier run in the output folder");
  run->add_flag("--quiet", quiet, "no progress lines");

  CLI::App* check = app.add_subcommand("check", "validate a case and print its derived units");
  check->add_option("case", casePath, "case file (TOML)")->required();
  check->add_option("--set", overrides, "override a case key: section.key=value")->take_all();
  check->add_flag("--print", print, "print the whole resolved case, defaults included, as TOML");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (rank() == 0) app.exit(e);
    return e.get_exit_code() == 0 ? 0 : 2;
  }

  try {
    const CaseConfig config = loadCase(casePath, overrides);
    Simulation simulation(config, MPI_COMM_WORLD);
    if (rank() == 0) {
      for (const auto& w : simulation.warnings()) fmt::print(stderr, "lbdem: warning: {}\n", w);
    }
    if (check->parsed()) {
      if (rank() == 0) {
        if (print) fmt::print("{}", toToml(config));
        else fmt::print("{}: valid\n{}\n", casePath, simulation.describe());
      }
      return 0;
    }
    RunOptions options;
    options.outDir = outDir.empty()
                         ? std::filesystem::path("runs") / std::filesystem::path(casePath).stem()
                         : std::filesystem::path(outDir);
    options.overwrite = overwrite;
    options.quiet = quiet;
    simulation.run(options);
    return 0;
  } catch (const InputError& e) {
    printError(e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  try {
    status = runMain(argc, argv);
  } catch (const std::exception& e) {
    // A failure on one rank during the run: the others may be waiting in a collective.
    fmt::print(stderr, "lbdem: error on rank {}: {}\n", rank(), e.what());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return status;
}
