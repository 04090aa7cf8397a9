#include "sweep.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <toml++/toml.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "case_config.h"
#include "checked_write.h"

extern char** environ;

namespace lbdem::coupling {

namespace fs = std::filesystem;

Sweep loadSweep(const std::string& path) {
  Sweep s;
  s.file = path;
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(
        path, "", fmt::format("line {}, column {}: {}", where.line, where.column, e.description()));
  }
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key != "base" && key != "case")
      throw InputError(path, key, "unknown key (a sweep has base and [[case]] tables)");
  }
  const auto base = root["base"].value<std::string>();
  if (!base) throw InputError(path, "base", "the base case file is required");
  fs::path b = *base;
  if (b.is_relative()) b = fs::path(path).parent_path() / b;
  s.base = b.lexically_normal().string();
  std::error_code ec;
  if (fs::equivalent(s.base, path, ec)) {
    throw InputError(path, "base",
                     fmt::format("\"{}\" is this sweep file itself; base names the case file "
                                 "(TOML with [domain], [fluid], ...) that every case starts from",
                                 *base));
  }
  const toml::array* cases = root["case"].as_array();
  if (!cases || cases->empty()) throw InputError(path, "case", "no [[case]] tables");
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < cases->size(); ++i) {
    const std::string where = fmt::format("case[{}]", i);
    const toml::table* t = cases->get(i)->as_table();
    if (!t) throw InputError(path, where, "expected a table");
    SweepCase c;
    const auto name = (*t)["name"].value<std::string>();
    if (!name || name->empty() || name->find_first_of("/\\ ") != std::string::npos) {
      throw InputError(path, where + ".name",
                       "every case needs a name usable as a folder name (no spaces or slashes)");
    }
    c.name = *name;
    if (seen[c.name]++)
      throw InputError(path, where + ".name", fmt::format("\"{}\" is used twice", c.name));
    if (const toml::array* set = (*t)["set"].as_array()) {
      for (const auto& o : *set) {
        const auto text = o.value<std::string>();
        if (!text)
          throw InputError(path, where + ".set", "expected strings \"section.key = value\"");
        c.overrides.push_back(*text);
      }
    }
    for (auto&& [k, v] : *t) {
      const std::string key(k.str());
      if (key != "name" && key != "set")
        throw InputError(path, where + "." + key, "unknown key (name, set)");
    }
    // Validate now, so that a typo stops the sweep before anything runs.
    loadCase(s.base, c.overrides);
    s.cases.push_back(c);
  }
  return s;
}

namespace {

pid_t launch(const std::string& self, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv = {self};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, self.c_str(), &actions, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start {}: error {}", self, rc));
  return pid;
}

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

// The first line of a failed case's error in its log ("lbdem: error: ..." without the prefix),
// else its last line; "" if the log says nothing.
std::string firstError(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  const std::string prefix = "lbdem: error: ";
  while (std::getline(in, line)) {
    const auto at = line.find(prefix);
    if (at != std::string::npos) return line.substr(at + prefix.size());
    if (!line.empty()) last = line;
  }
  return last;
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

int runSweep(const Sweep& sweep, const std::string& self, const std::string& outDir, bool overwrite,
             int jobs) {
  // The cases share the cores: each child runs cores / jobs OpenMP threads unless told otherwise.
  if (!std::getenv("OMP_NUM_THREADS")) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    setenv("OMP_NUM_THREADS",
           std::to_string(std::max(1u, cores / unsigned(std::max(1, jobs)))).c_str(), 1);
  }
  fs::create_directories(outDir);
  std::map<pid_t, std::size_t> running;
  std::vector<int> status(sweep.cases.size(), -1);
  std::size_t next = 0;
  auto reap = [&]() {
    int st = 0;
    const pid_t pid = ::wait(&st);
    if (pid <= 0) return;
    const std::size_t k = running[pid];
    running.erase(pid);
    status[k] = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : 1;
    fmt::print("sweep: {} finished with status {}\n", sweep.cases[k].name, status[k]);
    std::fflush(stdout);
  };
  while (next < sweep.cases.size() || !running.empty()) {
    while (next < sweep.cases.size() && int(running.size()) < std::max(1, jobs)) {
      const SweepCase& c = sweep.cases[next];
      const fs::path dir = fs::path(outDir) / c.name;
      fs::create_directories(dir);
      // Not --quiet: the case's log holds its whole output (units, progress, the last line).
      std::vector<std::string> args = {"run", sweep.base, "--out", dir.string()};
      if (overwrite) args.push_back("--overwrite");
      if (!c.overrides.empty()) {
        args.push_back("--set");
        args.insert(args.end(), c.overrides.begin(), c.overrides.end());
      }
      fmt::print("sweep: starting {} (log {})\n", c.name, (dir / "lbdem.log").string());
      std::fflush(stdout);
      running[launch(self, args, dir / "lbdem.log")] = next;
      ++next;
    }
    reap();
  }

  // The table: one row per case, from its summary; a failed case with its status and the
  // first line of its error.
  const fs::path table = fs::path(outDir) / "sweep.csv";
  std::string out = fmt::format("# lbdem sweep {}; SI units, 2D per unit depth\n", sweep.file);
  out +=
      "case,status,rate_ml_per_s,target_porosity,porosity_contact,porosity_hydraulic,steps,"
      "converged,max_speed_m_per_s,mean_speed_m_per_s,outlet_flux_m2_per_s,wall_time_s,error\n";
  int failed = 0;
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    const SweepCase& c = sweep.cases[k];
    const fs::path dir = fs::path(outDir) / c.name;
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
    if (status[k] != 0) {
      ++failed;
      error = firstError(dir / "lbdem.log");
      if (error.empty()) error = fmt::format("exit status {}", status[k]);
    }
    const nlohmann::json irrigation = object(s, "irrigation");
    const nlohmann::json packing = object(s, "packing");
    const bool converged = s.is_object() && s.contains("converged") && s["converged"].is_boolean();
    out += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csvField(c.name), status[k],
        number(irrigation, "rate_ml_per_s"), number(packing, "target_porosity"),
        number(packing, "porosity_contact"), number(packing, "porosity_hydraulic"),
        number(s, "steps"), converged ? (s["converged"].get<bool>() ? "true" : "false") : "",
        number(s, "max_speed_m_per_s"), number(s, "mean_speed_m_per_s"),
        number(irrigation, "outlet_flux_m2_per_s"), number(s, "wall_time_s"), csvField(error));
  }
  io::writeFileAtomic(table, out);
  fmt::print("sweep: {} cases, {} failed; table {}\n", sweep.cases.size(), failed, table.string());
  for (std::size_t k = 0; k < sweep.cases.size(); ++k) {
    if (status[k] != 0) {
      fmt::print("sweep: {} failed (status {}); its log: {}\n", sweep.cases[k].name, status[k],
                 (fs::path(outDir) / sweep.cases[k].name / "lbdem.log").string());
    }
  }
  return failed;
}

}  // namespace lbdem::coupling
