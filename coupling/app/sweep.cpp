// The sweep file (loadSweep: its base case, its cases and their names' checks), the command line
// of a case (caseArguments) and what the local runner and the Slurm emitter share: words for
// bash, folders, command.sh (sweep_internal.h). Running the cases: sweep_local.cpp, the emitted
// array: sweep_slurm.cpp, sweep.csv: sweep_table.cpp.
#include "sweep.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <filesystem>
#include <map>

#include "case_config.h"
#include "checked_write.h"
#include "sweep_internal.h"

namespace lbdem::coupling {

namespace fs = std::filesystem;

using namespace detail;

namespace detail {

// A case name as one line of a message: control characters escaped, a long one cut.
std::string shownName(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += ch;
    }
  }
  if (out.size() > 40) out = out.substr(0, 32) + fmt::format("... ({} bytes)", name.size());
  return out;
}

}  // namespace detail

namespace {

// Why a case name cannot be a folder name and a field of cases.txt, or "".
std::string nameProblem(const std::string& name) {
  if (name.empty()) return "an empty name";
  if (name == "." || name == "..") return "names the folder itself or its parent";
  if (name.find_first_of("/\\") != std::string::npos) return "a slash or backslash";
  if (name.find(' ') != std::string::npos) return "a space";
  for (const char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) {
      return ch == '\n' || ch == '\r'
                 ? "a line break (it would break the lines of cases.txt and the scripts)"
                 : "a control character (a tab, an escape ...: cases.txt separates its fields by "
                   "tabs)";
    }
  }
  // NAME_MAX of the usual file systems (ext4, xfs, btrfs, tmpfs, NFS).
  if (name.size() > 255) {
    return fmt::format("{} bytes, longer than the 255 a folder name can have", name.size());
  }
  return {};
}

}  // namespace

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
    if (!name) {
      throw InputError(path, where + ".name",
                       "every case needs a name usable as a folder name (no spaces or slashes)");
    }
    if (const std::string why = nameProblem(*name); !why.empty()) {
      throw InputError(path, where + ".name",
                       fmt::format("\"{}\": {}: every case needs a name usable as a folder name "
                                   "(no spaces, slashes or control characters, at most 255 bytes)",
                                   shownName(*name), why));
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

namespace detail {

// A word for bash: as it is when it holds only characters bash takes literally, else in single
// quotes.
std::string shellWord(const std::string& text) {
  static const char* plain =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%^";
  if (!text.empty() && text.find_first_not_of(plain) == std::string::npos) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string shellWords(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + shellWord(w);
  return out;
}

void makeFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw io::WriteError(
        fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));
  }
}

// An absolute, normal path without a trailing separator.
fs::path absolutePath(const std::string& path) {
  fs::path p = fs::absolute(path).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

// DIR/command.sh: the case's command line, to be run by hand as its sweep runs it, with the
// options given to it added (--restart DIR). Its output goes on in lbdem.log and its exit
// status to exit_status, so that --tabulate reports the outcome of the run it makes.
void writeCommandScript(const fs::path& dir, const std::string& about, const std::string& line) {
  const std::string folder = shellWord(dir.string());
  io::writeFileAtomic(
      dir / "command.sh",
      fmt::format("#!/bin/bash\n# {}\n# Options given to this script are added: --restart {} "
                  "continues the case from its\n# newest checkpoint. Its output is added to "
                  "lbdem.log and its exit status written to\n# {}, as the sweep does, so that "
                  "--tabulate reads the outcome of this run.\n"
                  "dir={}\n"
                  "rm -f \"$dir/{}\"\n"
                  "echo \"{} $(date -u '+%Y-%m-%dT%H:%M:%SZ'): $0 $*\" >> \"$dir/lbdem.log\"\n"
                  "{} \"$@\" >> \"$dir/lbdem.log\" 2>&1\n"
                  "status=$?\n"
                  "echo \"$status\" > \"$dir/{}\"\n"
                  "exit \"$status\"\n",
                  about, folder, kExitStatusFile, folder, kExitStatusFile, kAttemptMark, line,
                  kExitStatusFile));
  std::error_code ec;
  fs::permissions(dir / "command.sh", fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add, ec);
}

// A command line as one line of a comment: its words for bash, line breaks and other control
// characters escaped.
std::string commentLine(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    for (const char ch : shellWord(w)) {
      const unsigned char u = static_cast<unsigned char>(ch);
      out += u < 0x20 || u == 0x7f ? fmt::format("\\x{:02x}", u) : std::string(1, ch);
    }
  }
  return out;
}

}  // namespace detail

std::vector<std::string> caseArguments(const Sweep& sweep, const SweepCase& c,
                                       const std::string& dir, bool overwrite) {
  // Not --quiet: the case's log holds its whole output (units, progress, the last line).
  std::vector<std::string> args = {"run", sweep.base, "--out", dir};
  if (overwrite) args.push_back("--overwrite");
  if (!c.overrides.empty()) {
    args.push_back("--set");
    args.insert(args.end(), c.overrides.begin(), c.overrides.end());
  }
  return args;
}

}  // namespace lbdem::coupling
