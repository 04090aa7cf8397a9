// lbdem: the command-line driver.
//   lbdem run CASE.toml [--set section.key=value ...] [--out DIR] [--overwrite] [--restart DIR]
//   lbdem check CASE.toml [--set ...] [--print]
//   lbdem sweep SWEEP.toml [--out DIR] [--overwrite] [--jobs N]
//   lbdem sweep SWEEP.toml --emit slurm [--out DIR] [--overwrite] [--ranks N] [--threads T]
//               [--time HH:MM:SS] [--partition P] [--account A] [--mem SIZE]
//   lbdem sweep SWEEP.toml [--out DIR] --tabulate
//   lbdem bench [--json FILE] [--threads 1,2] [--quick]
//   lbdem image-packing IMAGE --pixel-size M [--out FILE] [--threshold L] [--solid-dark] [--method
//   M]
//   lbdem image-packing STACK [--pixel-size M] [--out FILE] [--threshold L] [--solid-dark]
// Exit status: 0 success, 2 invalid input (the message names file, key and reason),
// 1 failure during the run (divergence: the last good state written is named), 130 / 143 after
// SIGINT / SIGTERM (the run stopped after its current step and wrote a checkpoint).

#include <fmt/format.h>
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench.h"
#include "case_config.h"
#include "checked_write.h"
#include "image_packing.h"
#include "image_stack.h"
#include "output_folder.h"
#include "particle_file.h"
#include "simulation.h"
#include "stack_packing.h"
#include "sweep.h"

namespace {

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// IMAGE with the extension .csv (a NIfTI's .nii.gz both dropped; a folder's name plus .csv).
std::string defaultParticleFile(const std::string& image) {
  std::filesystem::path p(image);
  if (!p.has_filename()) p = p.parent_path();  // "scan/"
  if (p.extension() == ".gz") p.replace_extension();
  if (std::filesystem::is_directory(p)) return p.string() + ".csv";
  return p.replace_extension(".csv").string();
}

void printError(const std::string& message) {
  if (rank() == 0) {
    fmt::print(stderr, "lbdem: error: {}\n", message);
    std::fflush(stderr);
  }
}

// A number as a value of OPTION: decimal or scientific, finite, nothing after it.
std::optional<double> finiteNumber(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Checks of an option's text, before CLI11 converts it: a refusal reads "VALUE: expected ...",
// which CLI11 prefixes with the option ("--pixel-size: abc: expected a number ...").
CLI::Validator numberOption(const std::string& what, bool positive = false) {
  return CLI::Validator(
      [what, positive](std::string& text) -> std::string {
        const std::optional<double> v = finiteNumber(text);
        if (v && (!positive || *v > 0)) return {};
        return text + ": expected " + what;
      },
      positive ? "POSITIVE" : "NUMBER");
}
CLI::Validator wholeOption(const std::string& what, int lo, int hi) {
  return CLI::Validator(
      [what, lo, hi](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 9 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        if (digits && std::stoi(text) >= lo && std::stoi(text) <= hi) return {};
        return fmt::format("{}: expected {} from {} to {}", text, what, lo, hi);
      },
      "N");
}
CLI::Validator oneOf(const std::vector<std::string>& choices) {
  return CLI::Validator(
      [choices](std::string& text) -> std::string {
        if (std::find(choices.begin(), choices.end(), text) != choices.end()) return {};
        return fmt::format("{}: expected one of {}", text.empty() ? "\"\"" : text,
                           fmt::join(choices, ", "));
      },
      "CHOICE");
}

// A command-line mistake CLI11 found, as one line: the command it was in, CLI11's words, and
// where the options are listed ("lbdem: error: run: case is required (lbdem run --help)").
std::string usageLine(const CLI::App& app, const CLI::ParseError& e) {
  std::string what = e.what();
  std::replace(what.begin(), what.end(), '\n', ' ');
  std::string command;
  for (const CLI::App* sub : app.get_subcommands()) command = sub->get_name();
  if (command.empty()) {
    if (dynamic_cast<const CLI::RequiredError*>(&e) && what.rfind("A subcommand", 0) == 0)
      what = "a command is required: run, check, sweep, bench or image-packing";
    return fmt::format("lbdem: error: {} (lbdem --help)", what);
  }
  // An option's value refused by its check already names the option and the value.
  if (dynamic_cast<const CLI::ValidationError*>(&e))
    return fmt::format("lbdem: error: {} (lbdem {} --help)", what, command);
  return fmt::format("lbdem: error: {}: {} (lbdem {} --help)", command, what, command);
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
  run->add_flag("--quiet", quiet, "no start or progress lines (the result lines stay)");
  std::string restartDir;
  run->add_option("--restart", restartDir,
                  "continue from the newest complete checkpoint in this run folder (or this "
                  "checkpoint_<step> folder)");

  CLI::App* check = app.add_subcommand("check", "validate a case and print its derived units");
  check->add_option("case", casePath, "case file (TOML)")->required();
  check->add_option("--set", overrides, "override a case key: section.key=value")->take_all();
  check->add_flag("--print", print, "print the whole resolved case, defaults included, as TOML");

  CLI::App* image = app.add_subcommand(
      "image-packing",
      "identify the disks of an image of a section, or the spheres of a 3D image stack, and "
      "write a particle file");
  std::string imagePath, particleOut;
  double pixelSize = 0.0;
  std::optional<double> threshold;
  bool solidDark = false;
  std::string method = "distance";
  image
      ->add_option("image", imagePath,
                   "PNG, TIFF or PGM image of a section; or a 3D stack: a folder (DICOM series, "
                   "PNG or TIFF slices), NIfTI, a DICOM file or a multi-page TIFF")
      ->required();
  image
      ->add_option("--pixel-size", pixelSize,
                   "pixel (voxel) size [m]; a DICOM or NIfTI stack's own by default")
      ->check(numberOption("a number, the pixel size in metres"));
  image->add_option("--out", particleOut, "particle file to write (default: IMAGE with .csv)");
  image->add_option("--threshold", threshold, "grey level in [0, 1] (default: Otsu)")
      ->check(numberOption("a number, a grey level in [0, 1]"));
  image->add_flag("--solid-dark", solidDark, "the particles are the dark phase");
  image->add_option("--method", method, "distance or hough")->check(oneOf({"distance", "hough"}));
  app.add_subcommand("sweep", "run a sweep file's cases (see lbdem sweep --help)");

  CLI::App* bench =
      app.add_subcommand("bench", "measure memory bandwidth and MLUPS against its limit");
  BenchOptions benchOptions;
  bench->add_option("--json", benchOptions.jsonFile, "also write the figures as JSON");
  bench
      ->add_option("--threads", benchOptions.threads,
                   "OpenMP threads per rank to measure (default 1 2); 0: the automatic team of a "
                   "run, one per core, fewer where other processes keep cores busy")
      ->delimiter(',')
      ->check(wholeOption("a whole number of threads per rank (0: automatic)", 0, 1024));
  bench
      ->add_option("--seconds", benchOptions.secondsPerMeasurement,
                   "seconds per kernel figure (default 1)")
      ->check(numberOption("a positive number of seconds", true));
  bench->add_option("--packing", benchOptions.packingFile, "particle file of the packed bed");
  bench->add_option("--coupled-case", benchOptions.coupledCase, "case of the coupled step");
  bench->add_option("--coupled3d-case", benchOptions.coupled3dCase, "case of the 3D coupled step");
  bench
      ->add_option("--cases", benchOptions.cases,
                   "fluid, packed_bed, fluid3d, packed_bed3d, coupled, coupled3d, solute, "
                   "solute_bed, solute3d, solute_bed3d (default all)")
      ->delimiter(',')
      ->check(oneOf({"fluid", "packed_bed", "fluid3d", "packed_bed3d", "coupled", "coupled3d",
                     "solute", "solute_bed", "solute3d", "solute_bed3d"}));
  std::vector<std::string> benchPrecisions;
  bench
      ->add_option("--precision", benchPrecisions,
                   "precisions of the fluid kernel rows: double, single (default both)")
      ->delimiter(',')
      ->check(oneOf({"double", "single"}));
  bench->add_flag("--quick", benchOptions.quick,
                  "small arrays and short runs (checks that it works)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help
      if (rank() == 0) app.exit(e);
      return 0;
    }
    if (rank() == 0) fmt::print(stderr, "{}\n", usageLine(app, e));
    return 2;
  }

  try {
    if (image->parsed()) {
      ImagePackingOptions o;
      o.image = imagePath;
      o.pixelSize = pixelSize;
      o.threshold = threshold;
      o.solidIsDark = solidDark;
      o.method = *parseChoice<ImageMethod>(method);
      if (particleOut.empty()) particleOut = defaultParticleFile(imagePath);
      // Refused before the image is read: a name the file system cannot take.
      if (const std::string why = outputPathProblem(particleOut, 4, 0); !why.empty())
        throw InputError(imagePath, "--out", why);
      const bool stack = isImageStack(imagePath);
      const ImagePacking packing = stack ? packingFromStack(o) : packingFromImage(o);
      if (rank() == 0) {
        const int dimension = stack ? 3 : 2;
        writeParticleFile(particleOut, packing.particles, dimension);
        for (const auto& w : packing.warnings) fmt::print(stderr, "lbdem: warning: {}\n", w);
        // The particle file has no column for the fit residuals: they are listed here.
        std::size_t poor = 0, worst = 0;
        for (std::size_t k = 0; k < packing.fits.size(); ++k) {
          poor += packing.fits[k].poor ? 1 : 0;
          if (packing.fits[k].residualPx > packing.fits[worst].residualPx) worst = k;
        }
        const char* shapes = stack ? "spheres" : "disks";
        const char* unit = stack ? "voxels" : "px";
        std::string verdict;
        if (packing.inverted) verdict += "; the polarity looks inverted";
        if (poor > 0) verdict += fmt::format("; {} of the {} fit poorly", poor, shapes);
        if (!verdict.empty()) verdict += " (see the warnings)";
        const std::string size = stack
                                     ? fmt::format("{} x {} x {} voxels of {:.4g} m", packing.width,
                                                   packing.height, packing.depth, packing.voxelUnit)
                                     : fmt::format("{} x {} pixels", packing.width, packing.height);
        fmt::print(
            "{} ({}): {} {} (threshold {:.4f}, solid fraction {:.4f}, {} holes filled, {:.1f} % "
            "of the solid in {}, largest fit residual {:.2f} {}) written to {}{}\n",
            imagePath, size, packing.particles.size(), shapes, packing.threshold,
            packing.solidFraction, packing.holesFilled, 100 * packing.diskCoverage, shapes,
            packing.fits.empty() ? 0.0 : packing.fits[worst].residualPx, unit, particleOut,
            verdict);
        const std::string residualPx = fmt::format("residual [{}]", unit);
        if (stack)
          fmt::print("{:>6} {:>12} {:>12} {:>12} {:>12} {:>16} {:>14}\n", "id", "x [m]", "y [m]",
                     "z [m]", "r [m]", residualPx, "residual [m]");
        else
          fmt::print("{:>6} {:>12} {:>12} {:>12} {:>16} {:>14}\n", "id", "x [m]", "y [m]", "r [m]",
                     residualPx, "residual [m]");
        for (std::size_t k = 0; k < packing.particles.size(); ++k) {
          const Particle& p = packing.particles[k];
          const std::string z = stack ? fmt::format(" {:>12.6g}", p.z) : std::string();
          fmt::print("{:>6} {:>12.6g} {:>12.6g}{} {:>12.6g} {:>16.3f} {:>14.4g}{}\n", p.id, p.x,
                     p.y, z, p.radius, packing.fits[k].residualPx, packing.fits[k].residual,
                     packing.fits[k].poor ? "  poor fit" : "");
        }
      }
      return 0;
    }
    if (bench->parsed()) {
      if (!benchPrecisions.empty()) {
        benchOptions.precisions.clear();
        for (const std::string& p : benchPrecisions) {
          benchOptions.precisions.push_back(p == "single" ? lbdem::lbm::Precision::Single
                                                          : lbdem::lbm::Precision::Double);
        }
      }
      return runBench(benchOptions, MPI_COMM_WORLD);
    }
    const CaseConfig config = loadCase(casePath, overrides);
    // A run folder the file system cannot take, refused before the case's lattice and bed are
    // made (prepareOutputFolder checks it again).
    if (!outDir.empty()) {
      if (const std::string why = outputPathProblem(outDir, 0, kLongestNameInRunFolder);
          !why.empty())
        throw InputError(casePath, "--out", why);
    }
    if (check->parsed()) {
      // Validated as a run would be, without allocating the lattice (checkCase).
      std::vector<std::string> warnings;
      const std::string description = checkCase(config, MPI_COMM_WORLD, warnings);
      if (rank() == 0) {
        for (const auto& w : warnings) fmt::print(stderr, "lbdem: warning: {}\n", w);
        if (print)
          fmt::print("{}", toToml(config));
        else
          fmt::print("{}: valid\n{}\n", casePath, description);
      }
      return 0;
    }
    Simulation simulation(config, MPI_COMM_WORLD);
    if (rank() == 0) {
      for (const auto& w : simulation.warnings()) fmt::print(stderr, "lbdem: warning: {}\n", w);
    }
    RunOptions options;
    options.restart = restartDir;
    std::filesystem::path defaultOut =
        std::filesystem::path("runs") / std::filesystem::path(casePath).stem();
    if (!restartDir.empty()) {  // the run folder being continued
      const std::filesystem::path r(restartDir);
      defaultOut = std::filesystem::exists(r / "state.json") ? r.parent_path() : r;
    }
    options.outDir = outDir.empty() ? defaultOut : std::filesystem::path(outDir);
    options.overwrite = overwrite;
    options.quiet = quiet;
    const RunResult result = simulation.run(options);
    // Interrupted by SIGINT or SIGTERM: the checkpoint is written; the shell's convention.
    return result.signal ? 128 + result.signal : 0;
  } catch (const InputError& e) {
    printError(e.what());
    return 2;
  } catch (const RunFailure& e) {
    printError(e.what());
    return 1;
  } catch (const lbdem::io::WriteError& e) {
    // An output that could not be written ("PATH: No space left on device"): the collective
    // writers agree, so every rank is here with the same message.
    printError(e.what());
    return 1;
  }
}

// A whole number from lo to hi written in decimal digits alone, or none.
std::optional<int> wholeNumber(const std::string& text, int lo, int hi) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  const int v = std::stoi(text);
  return v >= lo && v <= hi ? std::optional<int>(v) : std::nullopt;
}

// A wall-time limit HH:MM:SS (hours of one to four digits, minutes and seconds of two, under
// 60), not zero.
bool wallTime(const std::string& text) {
  const auto first = text.find(':');
  if (first == std::string::npos || first < 1 || first > 4 || text.size() != first + 6 ||
      text[first + 3] != ':')
    return false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (k != first && k != first + 3 && !std::isdigit(static_cast<unsigned char>(text[k])))
      return false;
  }
  return text[first + 1] < '6' && text[first + 4] < '6' &&
         text.find_first_not_of("0:") != std::string::npos;
}

// A name for an #SBATCH line (a partition or account; a list of partitions with commas).
bool slurmName(const std::string& text) {
  return !text.empty() && text.size() <= 200 && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("_.,+:@-").find(c) != std::string::npos;
  });
}

// A size for #SBATCH --mem: a whole number of up to 12 digits, with an optional unit K, M, G, T.
bool slurmMemory(const std::string& text) {
  std::string digits = text;
  if (!digits.empty() && std::string("KMGTkmgt").find(digits.back()) != std::string::npos)
    digits.pop_back();
  return !digits.empty() && digits.size() <= 12 &&
         std::all_of(digits.begin(), digits.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

// A command line's mistake, told as one line naming the option and its value (exit status 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

// A sweep runs its cases as separate lbdem processes and needs no MPI itself.
int sweepMain(int argc, char** argv) {
  using namespace lbdem::coupling;
  CLI::App app{
      "lbdem sweep: run the cases of a sweep file, each in its own folder, and tabulate them; or "
      "write a Slurm job array that runs them on a cluster (--emit slurm) and tabulate its "
      "folders afterwards (--tabulate)",
      "lbdem sweep"};
  // Every mistake of the command line in one line.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("lbdem: error: {} (lbdem sweep --help)\n", e.what());
  });
  std::string file, outDir, jobsText = "1", emit, ranksText = "1", threadsText = "1",
                            time = "01:00:00", partition, account, memory;
  bool overwrite = false, tabulate = false;
  app.add_option("sweep", file, "sweep file (TOML)")->required();
  app.add_option("--out", outDir, "output folder (default: runs/<sweep name>)")->type_name("DIR");
  CLI::Option* overwriteFlag =
      app.add_flag("--overwrite", overwrite, "replace earlier runs of the cases");
  CLI::Option* jobsOption =
      app.add_option("--jobs", jobsText, "cases run at once (1 to 64, default 1)")->type_name("N");
  CLI::Option* emitOption =
      app.add_option("--emit", emit,
                     "run nothing: write DIR/sweep.slurm, a Slurm job array with one task per case")
          ->type_name("slurm");
  CLI::Option* tabulateFlag = app.add_flag(
      "--tabulate", tabulate,
      "run nothing: write DIR/sweep.csv from the case folders of an emitted sweep that ran");
  app.add_option("--ranks", ranksText, "with --emit: MPI ranks per case (default 1)")
      ->type_name("N")
      ->needs(emitOption);
  app.add_option("--threads", threadsText,
                 "with --emit: OpenMP threads per rank, --cpus-per-task (default 1)")
      ->type_name("T")
      ->needs(emitOption);
  app.add_option("--time", time,
                 "with --emit: wall-time limit per case, HH:MM:SS (default 01:00:00)")
      ->type_name("HH:MM:SS")
      ->needs(emitOption);
  app.add_option("--partition", partition, "with --emit: Slurm partition (default: the cluster's)")
      ->type_name("P")
      ->needs(emitOption);
  app.add_option("--account", account, "with --emit: Slurm account to charge (default: yours)")
      ->type_name("A")
      ->needs(emitOption);
  app.add_option("--mem", memory,
                 "with --emit: #SBATCH --mem, memory per node (Slurm's SIZE[K|M|G|T]; default: "
                 "1.25 x the estimate of the largest case)")
      ->type_name("SIZE")
      ->needs(emitOption);
  jobsOption->excludes(emitOption);
  jobsOption->excludes(tabulateFlag);
  tabulateFlag->excludes(emitOption);
  tabulateFlag->excludes(overwriteFlag);
  try {
    app.parse(argc - 1, argv + 1);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return e.get_exit_code() == 0 ? 0 : 2;
  }
  try {
    const auto jobs = wholeNumber(jobsText, 1, 64);
    if (!jobs)
      throw UsageError("--jobs " + jobsText + ": expected a whole number of cases from 1 to 64");
    BatchOptions batch;
    if (!emitOption->empty()) {
      if (emit != "slurm") {
        throw UsageError("--emit " + emit +
                         ": expected slurm (the one scheduler lbdem writes batch scripts for)");
      }
      const auto ranks = wholeNumber(ranksText, 1, 100000);
      if (!ranks) {
        throw UsageError("--ranks " + ranksText +
                         ": expected a whole number of MPI ranks per case from 1 to 100000");
      }
      const auto threads = wholeNumber(threadsText, 1, 1024);
      if (!threads) {
        throw UsageError("--threads " + threadsText +
                         ": expected a whole number of OpenMP threads per rank from 1 to 1024");
      }
      if (!wallTime(time)) {
        throw UsageError("--time " + time +
                         ": expected a wall-time limit HH:MM:SS (hours, minutes and seconds "
                         "under 60, not zero; e.g. 02:30:00)");
      }
      if (!partition.empty() && !slurmName(partition)) {
        throw UsageError("--partition " + partition +
                         ": expected a Slurm partition name (letters, digits, _ . , + : @ -)");
      }
      if (!account.empty() && !slurmName(account)) {
        throw UsageError("--account " + account +
                         ": expected a Slurm account name (letters, digits, _ . , + : @ -)");
      }
      batch.ranks = *ranks;
      batch.threads = *threads;
      batch.time = time;
      if (!memory.empty() && !slurmMemory(memory)) {
        throw UsageError("--mem " + memory +
                         ": expected a memory size for Slurm, a whole number with K, M, G or T "
                         "(e.g. 4G; M without one)");
      }
      batch.partition = partition;
      batch.account = account;
      batch.memory = memory;
      batch.calledAs.assign(argv, argv + argc);
    }
    const Sweep sweep = loadSweep(file);
    if (outDir.empty())
      outDir = (std::filesystem::path("runs") / std::filesystem::path(file).stem()).string();
    // The sweep's folder holds a folder per case, and each a run folder's files.
    if (const std::string why = outputPathProblem(outDir, 0, 2 * kLongestNameInRunFolder);
        !why.empty())
      throw InputError(file, "--out", why);
    const std::string self = std::filesystem::canonical("/proc/self/exe").string();
    if (!emitOption->empty()) {
      emitSlurm(sweep, self, outDir, overwrite, batch);
      return 0;
    }
    if (tabulate) return tabulateSweep(sweep, outDir) == 0 ? 0 : 1;
    return runSweep(sweep, self, outDir, overwrite, *jobs) == 0 ? 0 : 1;
  } catch (const UsageError& e) {
    fmt::print(stderr, "lbdem: error: {}\n", e.what());
    return 2;
  } catch (const InputError& e) {
    fmt::print(stderr, "lbdem: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "lbdem: error: {}\n", e.what());
    return 1;
  }
}

// The commands lbdem knows (main.cpp's subcommands and sweep).
constexpr const char* kCommands[] = {"run", "check", "sweep", "bench", "image-packing"};

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "sweep") return sweepMain(argc, argv);
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(std::begin(kCommands), std::end(kCommands),
                   [&](const char* c) { return std::string(argv[1]) == c; })) {
    fmt::print(stderr,
               "lbdem: error: \"{}\" is not a command; the commands are {} (lbdem --help)\n",
               argv[1], fmt::join(kCommands, ", "));
    return 2;
  }
  MPI_Init(&argc, &argv);
  int status = 0;
  try {
    status = runMain(argc, argv);
  } catch (const std::exception& e) {
    // A failure of one rank alone (the collective ones are caught in runMain): with others they
    // may be waiting in a collective, so the job is aborted; alone, it ends with one line.
    const bool outOfMemory = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
    const std::string what =
        outOfMemory
            ? std::string("out of memory (a coarser domain.dx, or more ranks on more nodes)")
            : std::string(e.what());
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size == 1) {
      fmt::print(stderr, "lbdem: error: {}\n", what);
      MPI_Finalize();
      return 1;
    }
    fmt::print(stderr, "lbdem: error on rank {}: {}\n", rank(), what);
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return status;
}
