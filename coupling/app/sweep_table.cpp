// sweep.csv: a row per case from its folder (summary.json, exit_status, the first line of a
// failed case's error in lbdem.log), written by the local sweep when its cases end and by
// --tabulate (tabulateSweep) for a sweep that ran elsewhere.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "case_config.h"
#include "checked_write.h"
#include "sweep.h"
#include "sweep_internal.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

using namespace detail;

namespace {

// A number of a summary's object, or "" when the summary, the key or its value is missing or
// null (a case that failed before writing it).
std::string number(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number()
             ? fmt::format("{:.6g}", j[key].get<double>())
             : "";
}

nlohmann::json object(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_object() ? j[key] : nlohmann::json::object();
}

// The outlet's volume flux: the irrigation's outlet side where the case has [irrigation], else
// the summary's own (the open sides' total, at its top level).
std::string outletFlux(const nlohmann::json& s, const nlohmann::json& irrigation, const char* key) {
  const std::string own = number(irrigation, key);
  return own.empty() ? number(s, key) : own;
}

bool startsWith(const std::string& line, const char* prefix) { return line.rfind(prefix, 0) == 0; }

// A line of MPI's or the scheduler's own banners rather than the case's: blank, a rule of
// dashes, equals signs or asterisks, Open MPI's "[host:pid] *** An error occurred in MPI_Init"
// block and its "[host:pid] Local abort before MPI_INIT completed ..." line, a line of srun's
// or slurmstepd's ("srun: error: node7: task 0: Exited with exit code 1"), or a line of the
// sweep's scripts.
bool bannerLine(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  if (first == std::string::npos) return true;
  // Open MPI's lines may start with "[host:pid] ".
  std::string rest = line.substr(first);
  if (rest[0] == '[') {
    const auto close = rest.find("] ");
    if (close != std::string::npos) rest = rest.substr(close + 2);
  }
  if (rest.empty() || rest[0] == '*') return true;
  if (line.find_first_not_of("-=* \t\r") == std::string::npos) return true;
  if (line.find("Local abort before MPI_INIT completed") != std::string::npos) return true;
  if (line.find("Local abort after MPI_FINALIZE") != std::string::npos) return true;
  return startsWith(line, "sweep.slurm: ") || startsWith(line, "command.sh: ") ||
         startsWith(line, "srun: ") || startsWith(line, "slurmstepd");
}

// The first line of a failed case's error in its log ("lbdem: error: ..." without the prefix);
// without one (a failure outside lbdem: MPI that could not start, a crash), the first line that
// is not a banner (bannerLine), else the last line; "" if the log says nothing. Of the last run
// the log holds.
std::string firstError(const fs::path& log) {
  std::ifstream in(log);
  std::string line, first, last, error;
  const std::string prefix = "lbdem: error: ";
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (startsWith(line, kAttemptMark) || startsWith(line, kTaskMark) ||
        startsWith(line, kEmittedMark)) {
      first.clear();
      last.clear();
      error.clear();
      continue;
    }
    const auto at = line.find(prefix);
    if (at != std::string::npos && error.empty()) error = line.substr(at + prefix.size());
    if (first.empty() && !bannerLine(line)) first = line;
    if (!line.empty()) last = line;
  }
  return !error.empty() ? error : !first.empty() ? first : last;
}

// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

}  // namespace

namespace detail {

// A case stopped by SIGINT or SIGTERM after its checkpoint (lbdem's 130 and 143).
bool interrupted(int status) { return status == 130 || status == 143; }

// What a case's folder says of its run: its exit status, or -1 when it has none (it has not
// run or not finished).
int readExitStatus(const fs::path& dir) {
  std::ifstream in(dir / kExitStatusFile);
  std::string text;
  if (!(in >> text) || text.empty() || text.size() > 3 ||
      text.find_first_not_of("0123456789") != std::string::npos) {
    return -1;
  }
  return std::stoi(text);
}

// outDir/sweep.csv: one row per case, from its summary; a failed case with its status and the
// first line of its error; a case that has not finished (status -1) as `unfinished`. Prints
// the totals and a line per case that failed; returns how many failed or have not finished.
int writeTable(const Sweep& sweep, const fs::path& outDir, const std::vector<int>& status) {
  const fs::path table = outDir / "sweep.csv";
  std::string out = fmt::format(
      "# lbdem sweep {}; SI units, 2D per unit depth (the outlet flux of a 2D case in "
      "m^2/s, of a 3D case in m^3/s)\n",
      sweep.file);
  out +=
      "case,status,rate_ml_per_s,target_porosity,porosity_contact,porosity_hydraulic,steps,"
      "converged,max_speed_m_per_s,mean_speed_m_per_s,outlet_flux_m2_per_s,outlet_flux_m3_per_s,"
      "wall_time_s,tracer_hydraulic_residence_time_s,tracer_mean_residence_time_s,"
      "tracer_mean_over_hydraulic,tracer_peclet,tracer_dispersion_m2_per_s,"
      "tracer_mobile_fraction,tracer_exchange_rate_per_s,tracer_recovered_fraction,error\n";
  int failed = 0, unfinished = 0, stopped = 0;
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    const SweepCase& c = sweep.cases[k];
    const fs::path dir = outDir / c.name;
    nlohmann::json s;
    if (status[k] == 0) {
      std::ifstream in(dir / "summary.json");
      if (in) {
        try {
          s = nlohmann::json::parse(in);
        } catch (const std::exception&) {
        }
      }
    }
    std::string error;
    if (status[k] < 0) {
      ++unfinished;
      error = fmt::format("not finished: no {} in its folder", kExitStatusFile);
    } else if (interrupted(status[k])) {
      ++stopped;
      error = fmt::format(
          "interrupted: stopped by signal {} after its checkpoint; {} --restart {} continues it",
          status[k] - 128, (dir / "command.sh").string(), dir.string());
    } else if (status[k] != 0) {
      ++failed;
      error = firstError(dir / "lbdem.log");
      if (error.empty()) error = fmt::format("exit status {}", status[k]);
    }
    const nlohmann::json irrigation = object(s, "irrigation");
    const nlohmann::json packing = object(s, "packing");
    // A case with a [tracer] section: its residence times and fitted models (summary.json).
    const nlohmann::json tracer = object(s, "tracer");
    const nlohmann::json ade = object(tracer, "advection_dispersion_fit");
    const nlohmann::json mim = object(tracer, "mobile_immobile_fit");
    const bool converged = s.is_object() && s.contains("converged") && s["converged"].is_boolean();
    out += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csvField(c.name),
        status[k] < 0            ? std::string("unfinished")
        : interrupted(status[k]) ? std::string("interrupted")
                                 : std::to_string(status[k]),
        number(irrigation, "rate_ml_per_s"), number(packing, "target_porosity"),
        number(packing, "porosity_contact"), number(packing, "porosity_hydraulic"),
        number(s, "steps"), converged ? (s["converged"].get<bool>() ? "true" : "false") : "",
        number(s, "max_speed_m_per_s"), number(s, "mean_speed_m_per_s"),
        outletFlux(s, irrigation, "outlet_flux_m2_per_s"),
        outletFlux(s, irrigation, "outlet_flux_m3_per_s"), number(s, "wall_time_s"),
        number(tracer, "hydraulic_residence_time_s"), number(tracer, "mean_residence_time_s"),
        number(tracer, "mean_over_hydraulic"), number(ade, "peclet"),
        number(ade, "dispersion_m2_per_s"), number(mim, "mobile_fraction"),
        number(mim, "exchange_rate_per_s"), number(tracer, "recovered_fraction"), csvField(error));
  }
  io::writeFileAtomic(table, out);
  if (stopped > 0) {
    fmt::print(
        "sweep: {} cases, {} failed, {} interrupted, {} not started or not finished; table "
        "{}\n",
        sweep.cases.size(), failed, stopped, unfinished, table.string());
  } else if (unfinished > 0) {
    fmt::print("sweep: {} cases, {} failed, {} not finished; table {}\n", sweep.cases.size(),
               failed, unfinished, table.string());
  } else {
    fmt::print("sweep: {} cases, {} failed; table {}\n", sweep.cases.size(), failed,
               table.string());
  }
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    const fs::path dir = outDir / sweep.cases[k].name;
    if (status[k] < 0) {
      fmt::print("sweep: {} has not finished (no {})\n", sweep.cases[k].name,
                 (dir / kExitStatusFile).string());
    } else if (interrupted(status[k])) {
      fmt::print("sweep: {} was interrupted (signal {}); {} --restart {} continues it\n",
                 sweep.cases[k].name, status[k] - 128, (dir / "command.sh").string(), dir.string());
    } else if (status[k] != 0) {
      fmt::print("sweep: {} failed (status {}); its log: {}\n", sweep.cases[k].name, status[k],
                 (dir / "lbdem.log").string());
    }
  }
  return failed + unfinished + stopped;
}

}  // namespace detail

int tabulateSweep(const Sweep& sweep, const std::string& outDir) {
  if (!fs::is_directory(outDir)) {
    throw InputError(sweep.file, "--out",
                     fmt::format("{}: no such folder; --tabulate reads the case folders of a "
                                 "sweep emitted there (--emit slurm) and run",
                                 outDir));
  }
  std::vector<int> status;
  for (const SweepCase& c : sweep.cases)
    status.push_back(readExitStatus(fs::path(outDir) / c.name));
  return writeTable(sweep, outDir, status);
}

}  // namespace lbdem::coupling
