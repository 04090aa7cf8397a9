// The static checks of LiggghtsEngine (liggghts_engine.h) on text only, before LIGGGHTS could
// end the process on it: checkDeck / preflight / scanDeck read the user's deck (and the files
// it includes), checkRestartPath looks at a file name that goes into a LIGGGHTS command. No
// LIGGGHTS header is needed here.
//
// How LIGGGHTS 3.8.0 reads a deck, as far as these checks follow it: a command is one line,
// continued by '&' as its last non-blank character; '#' outside quotes starts a comment; words
// are separated by blanks, and a word in "...", '...' or """...""" keeps its blanks (the
// quotes go). `include FILE` opens FILE as named, i.e. relative to the current directory of
// the process, not to the deck's folder (input.cpp: fopen of the name; "Cannot open input
// script" otherwise). `${NAME}`, `$X` (one character) and `$(expression)` are substituted
// when a command runs, also inside the commands of an `if` and the text of a `print`, and a
// name that is no variable ends LIGGGHTS with MPI_Abort ("Substitution for illegal
// variable"); `v_NAME` reads a variable inside an expression. In `units si` the default time
// step is 1e-8 s.

#include "liggghts_deck.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "liggghts_engine.h"

namespace lbdem::coupling {

namespace detail {

// What LIGGGHTS takes as one file-name word in a command: no blanks (word separators), quotes,
// '#' (comment), '$' (substitution), '&' (continuation), '*' and '%' (write_restart and
// read_restart replace them by the step and the processor); empty is not a name.
std::string badFileWord(const std::string& path) {
  if (path.empty()) return "an empty path";
  for (char c : path) {
    if (std::isspace(static_cast<unsigned char>(c)) || std::strchr("'\"#$&*%", c))
      return std::string("the character '") + c +
             "' in it, which LIGGGHTS cannot take in a file name";
  }
  return "";
}

}  // namespace detail

namespace {

namespace fs = std::filesystem;
using detail::kCouplingStyle;
using detail::kEnforce2dStyle;

// LIGGGHTS 3.8's fix styles that move particles under the forces on them.
const std::set<std::string> kIntegrators = {"nve/sphere",  "nve/asphere",       "nve",
                                            "nve/limit",   "nve/line",          "nve/superquadric",
                                            "multisphere", "multisphere/break", "rigid"};
constexpr const char* kIntegratorList =
    "nve/sphere, nve/asphere, nve, nve/limit, nve/line, nve/superquadric, multisphere, rigid";
constexpr int kMaxIncludeDepth = 16;
constexpr std::uintmax_t kMaxDeckBytes = std::uintmax_t(16) << 20;  // per file

// One command of the deck as LIGGGHTS would see it (before substitution).
struct Command {
  std::string file;  // as named (the deck's path, or the include's name)
  int line = 0;      // its first line
  std::vector<std::string> words;
  std::string text;     // comments and continuations removed; quotes kept
  bool branch = false;  // one of the commands of an `if` (runs only if its condition holds)
};

struct Deck {
  std::vector<Command> commands;        // in the order of the files, includes in place
  std::vector<std::string> unfollowed;  // "FILE:LINE: include NAME (why)"
  int lastLine = 0;                     // the top deck's last line
};

// The words of a command: blanks separate them; "...", '...' and """...""" keep blanks.
std::vector<std::string> splitWords(const std::string& cmd) {
  std::vector<std::string> w;
  std::size_t k = 0;
  const std::size_t n = cmd.size();
  while (k < n) {
    while (k < n && std::isspace(static_cast<unsigned char>(cmd[k]))) ++k;
    if (k >= n) break;
    std::string word;
    if (cmd.compare(k, 3, "\"\"\"") == 0) {
      const std::size_t end = cmd.find("\"\"\"", k + 3);
      word = cmd.substr(k + 3, end == std::string::npos ? std::string::npos : end - k - 3);
      k = end == std::string::npos ? n : end + 3;
    } else if (cmd[k] == '"' || cmd[k] == '\'') {
      const char q = cmd[k];
      const std::size_t end = cmd.find(q, k + 1);
      word = cmd.substr(k + 1, end == std::string::npos ? std::string::npos : end - k - 1);
      k = end == std::string::npos ? n : end + 1;
    } else {
      const std::size_t start = k;
      while (k < n && !std::isspace(static_cast<unsigned char>(cmd[k]))) ++k;
      word = cmd.substr(start, k - start);
    }
    w.push_back(word);
  }
  return w;
}

std::string stripComment(std::string cmd) {
  char quote = 0;
  for (std::size_t k = 0; k < cmd.size(); ++k) {
    const char c = cmd[k];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      cmd.erase(k);
      break;
    }
  }
  return cmd;
}

void readFile(const std::string& path, const std::string& deckDir, int depth, Deck& deck, bool top);

// The commands of an `if` (after then, elif COND, else), as branch commands.
void addBranches(const Command& c, Deck& deck) {
  for (std::size_t k = 2; k < c.words.size(); ++k) {
    if (c.words[k] == "elif") {
      ++k;  // its condition
      continue;
    }
    if (c.words[k] == "then" || c.words[k] == "else") continue;
    Command b;
    b.file = c.file;
    b.line = c.line;
    b.text = c.words[k];
    b.words = splitWords(b.text);
    b.branch = true;
    if (b.words.empty()) continue;
    if (b.words[0] == "include")
      deck.unfollowed.push_back(c.file + ":" + std::to_string(c.line) + ": include " +
                                (b.words.size() > 1 ? b.words[1] : std::string()) +
                                " (a command of an `if`)");
    deck.commands.push_back(b);
    if (b.words[0] == "if") addBranches(b, deck);
  }
}

void readFile(const std::string& path, const std::string& deckDir, int depth, Deck& deck,
              bool top) {
  std::error_code ec;
  const char* what = top ? "the LIGGGHTS deck" : "the included file";
  if (!fs::exists(path, ec))
    throw std::invalid_argument(path + ": cannot open " + what + ": no such file");
  if (fs::is_directory(path, ec))
    throw std::invalid_argument(path + ": cannot open " + what + ": it is a directory");
  // A device or a pipe (/dev/zero) would be read without end.
  if (!fs::is_regular_file(path, ec))
    throw std::invalid_argument(path + ": cannot read " + what + ": not a regular file");
  if (fs::file_size(path, ec) > kMaxDeckBytes)
    throw std::invalid_argument(path + ": " + what + " is larger than " +
                                std::to_string(kMaxDeckBytes >> 20) +
                                " MiB: not a LIGGGHTS input script");
  std::ifstream in(path);
  if (!in)
    throw std::invalid_argument(path + ": cannot open " + what + ": " + std::strerror(errno));

  int lineNo = 0;
  std::string raw;
  while (std::getline(in, raw)) {
    ++lineNo;
    const int start = lineNo;
    // '&' as the last non-blank character continues the command on the next line.
    std::string cmd = raw;
    for (;;) {
      const auto last = cmd.find_last_not_of(" \t\r");
      if (last == std::string::npos || cmd[last] != '&') break;
      cmd.erase(last);
      std::string next;
      if (!std::getline(in, next)) break;
      ++lineNo;
      cmd += " " + next;
    }
    Command c;
    c.file = path;
    c.line = start;
    c.text = stripComment(cmd);
    c.words = splitWords(c.text);
    if (c.words.empty()) continue;
    deck.commands.push_back(c);
    const std::string where = path + ":" + std::to_string(start) + ": ";
    if (c.words[0] == "if") {
      addBranches(c, deck);
    } else if (c.words[0] == "jump" && c.words.size() >= 2 && c.words[1] != "SELF") {
      deck.unfollowed.push_back(where + "jump " + c.words[1] + " (another file)");
    } else if (c.words[0] == "include" && c.words.size() >= 2) {
      const std::string& name = c.words[1];
      if (name.find('$') != std::string::npos) {
        deck.unfollowed.push_back(where + "include " + name + " (its name needs a variable)");
        continue;
      }
      if (depth >= kMaxIncludeDepth)
        throw std::invalid_argument(where + "include " + name + ": includes nested " +
                                    std::to_string(kMaxIncludeDepth) +
                                    " deep (does a file include itself?)");
      if (!fs::exists(name, ec)) {
        const fs::path besideDeck = fs::path(deckDir) / name;
        const std::string cwd = fs::current_path(ec).string();
        if (fs::path(name).is_relative() && fs::exists(besideDeck, ec))
          throw std::invalid_argument(
              where + "include " + name + ": no such file in the current directory " + cwd +
              " (LIGGGHTS opens an include file relative to the current directory, not to the "
              "deck's folder): name it as " +
              besideDeck.lexically_normal().string() + " or run lbdem from " + deckDir);
        throw std::invalid_argument(where + "include " + name +
                                    ": no such file (LIGGGHTS opens it relative to the "
                                    "current directory, " +
                                    cwd + ")");
      }
      readFile(name, deckDir, depth + 1, deck, false);
    }
  }
  if (in.bad())
    throw std::invalid_argument(path + ":" + std::to_string(lineNo) + ": read error in " + what);
  if (top) deck.lastLine = lineNo;
}

bool isWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The variables a command's text reads: ${NAME}, $X and v_NAME (also inside $(...)).
std::vector<std::string> variablesRead(const std::string& text) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '$' && k + 1 < text.size()) {
      if (text[k + 1] == '{') {
        const std::size_t end = text.find('}', k + 2);
        if (end == std::string::npos) continue;
        const std::string name = text.substr(k + 2, end - k - 2);
        bool plain = !name.empty();
        for (char c : name) plain = plain && isWordChar(c);
        if (plain) names.push_back(name);
      } else if (std::isalpha(static_cast<unsigned char>(text[k + 1]))) {
        names.push_back(std::string(1, text[k + 1]));
      }
    } else if (text.compare(k, 2, "v_") == 0 && (k == 0 || !isWordChar(text[k - 1]))) {
      std::size_t end = k + 2;
      while (end < text.size() && isWordChar(text[end])) ++end;
      if (end > k + 2) names.push_back(text.substr(k + 2, end - k - 2));
    }
  }
  return names;
}

// The variables a command defines (`variable NAME STYLE ...`, also among the commands of an
// if), and the first command that gives one of them a value with another style than `index`
// (which replaces a value lbdem set; an index variable does not).
void variablesDefined(const Command& c, std::set<std::string>& names,
                      std::map<std::string, const Command*>& replacing) {
  if (c.words.size() < 2 || c.words[0] != "variable") return;
  names.insert(c.words[1]);
  if (c.words.size() >= 3 && c.words[2] != "index" && c.words[2] != "delete" &&
      !replacing.count(c.words[1]))
    replacing[c.words[1]] = &c;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k) s += (k ? ", ${" : "${") + names[k] + "}";
  return s;
}

std::string formatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A number as LIGGGHTS reads a literal, or NaN.
double literal(const std::string& word) {
  if (word.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  return (end && *end == 0) ? v : NAN;
}

// A group of lbdem's variables that carries one or more case keys.
struct KeyGroup {
  const char* keys;                // the case keys, as the warning names them
  std::vector<const char*> names;  // the variables
  const char* what;                // "its own gravity"
  bool (*sets)(const Command&);    // a command that sets the same itself
};

bool setsGravity(const Command& c) {
  return c.words.size() >= 4 && c.words[0] == "fix" && c.words[3] == "gravity";
}
bool setsMaterial(const Command& c) {
  return c.words.size() >= 5 && c.words[0] == "fix" && c.words[3] == "property/global" &&
         (c.words[4] == "youngsModulus" || c.words[4] == "poissonsRatio" ||
          c.words[4] == "coefficientRestitution" || c.words[4] == "coefficientFriction");
}
bool setsDensity(const Command& c) {
  if (c.words.empty() || !(c.words[0] == "set" || c.words[0] == "fix")) return false;
  for (const auto& w : c.words)
    if (w == "density") return true;
  return false;
}
bool setsTimestep(const Command& c) { return c.words[0] == "timestep"; }
bool setsBox(const Command& c) {
  return !c.words.empty() &&
         (c.words[0] == "create_box" ||
          (c.words[0] == "region" && c.words.size() >= 3 && c.words[2] == "block"));
}

}  // namespace

namespace detail {

DeckFacts scanDeck(const LiggghtsSetup& setup, bool full) {
  const std::string& path = setup.deck;
  const int dimension = setup.dimension;
  if (dimension != 2 && dimension != 3)
    throw std::invalid_argument(path + ": LiggghtsEngine::checkDeck: dimension " +
                                std::to_string(dimension) + ", expected 2 or 3");
  const bool threeD = dimension == 3;
  const std::string want = threeD ? "3" : "2";
  Deck deck;
  readFile(path, fs::path(path).parent_path().string(), 0, deck, true);
  const std::string end = path + ":" + std::to_string(deck.lastLine) + ": ";
  const bool followed = deck.unfollowed.empty();

  int dimLine = 0, otherDimLine = 0, couplingLine = 0, enforceLine = 0, branchCoupling = 0;
  int branchDim = 0;
  std::string dimFile, otherDimFile, enforceFile, otherDim, couplingId, couplingFile;
  for (const Command& c : deck.commands) {
    const auto& w = c.words;
    const std::string where = c.file + ":" + std::to_string(c.line) + ": ";
    if (c.branch) {
      if (w[0] == "fix" && w.size() >= 4 && w[3] == kCouplingStyle) ++branchCoupling;
      if (w[0] == "dimension" && w.size() >= 2 && w[1] == want) ++branchDim;
      continue;
    }
    if (w[0] == "dimension" && w.size() >= 2) {
      if (w[1] == want) {
        if (!dimLine) dimLine = c.line;
      } else if (!otherDimLine) {
        otherDimLine = c.line;
        otherDimFile = c.file;
        otherDim = w[1];
      }
    } else if (w[0] == "fix" && w.size() >= 4 && w[3] == kCouplingStyle) {
      if (couplingLine)
        throw std::invalid_argument(where +
                                    "a second fix couple/lb/onetoone (the first is on line " +
                                    std::to_string(couplingLine) + "): LIGGGHTS allows only one");
      couplingLine = c.line;
      couplingId = w[1];
      couplingFile = c.file;
      if (enforceLine && !threeD)
        throw std::invalid_argument(
            enforceFile + ":" + std::to_string(enforceLine) +
            ": fix enforce2d comes before fix couple/lb/onetoone (line " +
            std::to_string(couplingLine) +
            (c.file == enforceFile ? std::string() : " of " + c.file) +
            "): define the coupling fix first, so that enforce2d zeroes the z components of "
            "the hydrodynamic loads after the coupling fix has added them");
    } else if (w[0] == "fix" && w.size() >= 4 && w[3] == kEnforce2dStyle) {
      if (!enforceLine) {
        enforceLine = c.line;
        enforceFile = c.file;
      }
    } else if (w[0] == "unfix" && w.size() >= 2 && couplingLine && w[1] == couplingId) {
      throw std::invalid_argument(where + "unfix " + couplingId +
                                  " removes the fix couple/lb/onetoone lbdem couples through");
    }
  }

  if (otherDimLine && threeD)
    throw std::invalid_argument(otherDimFile + ":" + std::to_string(otherDimLine) + ": dimension " +
                                otherDim +
                                ": the case is 3D (domain.dimension = 3), the deck needs "
                                "`dimension 3` (a 2D deck needs a 2D case)");
  if (otherDimLine)
    throw std::invalid_argument(otherDimFile + ":" + std::to_string(otherDimLine) + ": dimension " +
                                otherDim +
                                ": the case is 2D (domain.dimension = 2), the deck needs "
                                "`dimension 2` (a 3D deck needs a 3D case)");
  // LIGGGHTS' default dimension is 3: a 3D deck needs no `dimension` line.
  if (!dimLine && !threeD && !branchDim && followed)
    throw std::invalid_argument(
        end + "no `dimension 2` line in the deck (lbdem couples in 2D; put it before create_box)");
  if (threeD && enforceLine)
    throw std::invalid_argument(enforceFile + ":" + std::to_string(enforceLine) +
                                ": fix enforce2d in a 3D deck (the case is 3D, domain.dimension "
                                "= 3): it would zero the z components of every force and the x "
                                "and y components of every torque; remove it");
  if (setup.coupled && !couplingLine && !branchCoupling && followed) {
    if (threeD)
      throw std::invalid_argument(
          end +
          "no `fix ID all couple/lb/onetoone` in the deck (lbdem hands the hydrodynamic loads "
          "to LIGGGHTS through it): add one");
    const std::string hint = enforceLine
                                 ? "before line " + std::to_string(enforceLine) + " (fix enforce2d)"
                                 : "before fix enforce2d";
    throw std::invalid_argument(
        (enforceLine ? enforceFile + ":" + std::to_string(enforceLine) + ": " : end) +
        "no `fix ID all couple/lb/onetoone` in the deck (lbdem hands the hydrodynamic loads "
        "to LIGGGHTS through it): add one " +
        hint);
  }

  DeckFacts facts;
  if (!followed) {
    std::string list;
    for (const auto& u : deck.unfollowed) list += (list.empty() ? "" : "; ") + u;
    facts.warnings.push_back(path + ": the pre-flight check does not follow " + list +
                             "; what it would check there is checked once LIGGGHTS has run the "
                             "deck");
  }
  if (!full) return facts;

  // The variables lbdem sets, and those the deck defines.
  std::map<std::string, double> set;
  for (const auto& [name, value] : setup.variables) set[name] = value;
  std::set<std::string> known = {kRestartingVariable, kRestartFileVariable, kRunDirVariable};
  for (const auto& [name, value] : setup.variables) known.insert(name);
  std::set<std::string> defined;
  std::map<std::string, const Command*> replacing;
  for (const Command& c : deck.commands) variablesDefined(c, defined, replacing);
  std::set<std::string> read;
  const std::string varKey = setup.coupled ? "dem.variables." : "packing.variables.";
  for (const Command& c : deck.commands) {
    if (c.branch) continue;  // its text is part of its `if` command's
    for (const std::string& name : variablesRead(c.text)) {
      read.insert(name);
      if (name == kRunDirVariable) facts.usesRunDir = true;
      if (known.count(name) || defined.count(name) || !followed) continue;
      const std::string where = c.file + ":" + std::to_string(c.line) + ": ";
      if (!threeD && (name == "zmin" || name == "zmax" || name == "gz"))
        throw std::invalid_argument(where + "${" + name + "}: lbdem sets " + name +
                                    " for 3D cases only (domain.dimension = 3), and the deck "
                                    "does not define it");
      throw std::invalid_argument(where + "${" + name +
                                  "}: no such variable: lbdem does not set it and the deck does "
                                  "not define it (LIGGGHTS would stop on it); set it in the case "
                                  "file as " +
                                  varKey + name + " = VALUE");
    }
  }

  if (setup.coupled) {
    // An integrator: without one no particle moves.
    bool integrator = false;
    for (const Command& c : deck.commands)
      if (c.words[0] == "fix" && c.words.size() >= 4 && kIntegrators.count(c.words[3]))
        integrator = true;
    if (!integrator && followed)
      throw std::invalid_argument(
          end +
          "no integrator in the deck: LIGGGHTS would move no particle, whatever the loads; add "
          "`fix integrate all nve/sphere` after the coupling fix (or another integrator of "
          "LIGGGHTS 3.8: " +
          std::string(kIntegratorList) + ")");

    // The time step: the last `timestep` outside any `if` must be dem.dt.
    const auto dt = set.find("dt_dem");
    const Command* last = nullptr;
    bool inBranch = false;
    for (const Command& c : deck.commands)
      if (c.words[0] == "timestep") {
        if (c.branch)
          inBranch = true;
        else {
          last = &c;
          inBranch = false;
        }
      }
    if (dt != set.end()) {
      if (!last && !inBranch && followed)
        throw std::invalid_argument(
            end +
            "no `timestep` in the deck: LIGGGHTS would step the DEM by its default, 1e-08 "
            "s, while the case has dem.dt = " +
            formatNumber(dt->second) + " s; add `timestep ${dt_dem}`");
      if (last && !inBranch && last->words.size() >= 2) {
        const std::string& word = last->words[1];
        double v = literal(word);
        if (std::isnan(v) && word.size() > 3 && word.compare(0, 2, "${") == 0 &&
            word.back() == '}') {
          const std::string name = word.substr(2, word.size() - 3);
          const auto it = set.find(name);
          // A variable the deck gives another value is checked once LIGGGHTS has run it.
          if (it != set.end() && !replacing.count(name)) v = it->second;
        }
        if (!std::isnan(v) && std::abs(v - dt->second) > 1e-12 * std::abs(dt->second))
          throw std::invalid_argument(
              last->file + ":" + std::to_string(last->line) + ": timestep " + word +
              ": the deck steps the DEM by " + formatNumber(v) +
              " s, the case by dem.dt = " + formatNumber(dt->second) +
              " s (LIGGGHTS would run the particles at " + formatNumber(v / dt->second) +
              " times the fluid's time); write `timestep ${dt_dem}`, or set dem.dt");
      }
    }
  }

  // The case keys the deck ignores: a group of lbdem's variables it never reads.
  // dem.dt: a coupled deck's time step is checked above; a pour deck may step as it likes,
  // which is said.
  std::vector<KeyGroup> groups = {
      {"dem.gravity", {"gx", "gy", "gz"}, "its own gravity", &setsGravity},
      {"dem.density", {"rho_p"}, "its own particle density", &setsDensity},
      {"dem.young, dem.poisson, dem.restitution, dem.friction",
       {"young", "poisson", "restitution", "friction"},
       "its own contact material",
       &setsMaterial},
      {threeD ? "domain.width, domain.height, domain.depth" : "domain.width, domain.height",
       {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"},
       "its own box",
       &setsBox},
  };
  if (!setup.coupled) groups.push_back({"dem.dt", {"dt_dem"}, "its own time step", &setsTimestep});
  std::string ignored;
  bool anyReplaced = false;
  if (followed) {
    for (const KeyGroup& g : groups) {
      std::vector<std::string> names;
      bool used = false;
      const Command* replaced = nullptr;
      std::string replacedName;
      for (const char* n : g.names) {
        if (!set.count(n)) continue;
        names.push_back(n);
        used = used || read.count(n);
        if (replacing.count(n) && !replaced) {
          replaced = replacing[n];
          replacedName = n;
        }
      }
      if (replaced) {
        ignored += std::string(ignored.empty() ? "" : "; ") + g.keys + ": the deck replaces ${" +
                   replacedName + "} (line " + std::to_string(replaced->line) +
                   (replaced->file == path ? std::string() : " of " + replaced->file) +
                   ": `variable " + replacedName + " " + replaced->words[2] + "`)";
        anyReplaced = true;
        continue;
      }
      if (names.empty() || used) continue;
      int line = 0;
      std::string file;
      for (const Command& c : deck.commands)
        if (!line && g.sets(c)) {
          line = c.line;
          file = c.file;
        }
      if (!line && std::string(g.keys) == "dem.gravity") {
        bool zero = true;
        for (const auto& n : names) zero = zero && set[n] == 0.0;
        if (zero) continue;  // no gravity either way
      }
      std::string why = g.keys + std::string(": the deck ");
      if (line)
        why += "sets " + std::string(g.what) + " (line " + std::to_string(line) +
               (file == path ? std::string() : " of " + file) + ") and never uses " +
               joinNames(names);
      else
        why += "never uses " + joinNames(names);
      ignored += (ignored.empty() ? "" : "; ") + why;
    }
  }
  if (anyReplaced)
    ignored += " (`variable NAME index VALUE` gives a default that does not replace lbdem's value)";
  if (!ignored.empty())
    facts.warnings.push_back(path +
                             ": the deck ignores these case keys (LIGGGHTS runs with the "
                             "deck's values): " +
                             ignored);
  return facts;
}

}  // namespace detail

void LiggghtsEngine::checkDeck(const std::string& path, int dimension) {
  LiggghtsSetup setup;
  setup.deck = path;
  setup.dimension = dimension;
  detail::scanDeck(setup, false);
}

std::vector<std::string> LiggghtsEngine::preflight(const LiggghtsSetup& setup) {
  return detail::scanDeck(setup, true).warnings;
}

void LiggghtsEngine::checkRestartPath(const std::string& path) {
  const std::string bad = detail::badFileWord(path);
  if (!bad.empty()) throw std::invalid_argument(path + ": LIGGGHTS restart file: " + bad);
}

}  // namespace lbdem::coupling
