// The static checks of LiggghtsEngine (liggghts_engine.h) on text only, before LIGGGHTS could
// end the process on it: checkDeck / preflight / scanDeck check the commands of the user's deck
// (and of the files it includes, as deck_text.cpp reads them), checkRestartPath looks at a file
// name that goes into a LIGGGHTS command. No LIGGGHTS header is needed here. How LIGGGHTS 3.8.0
// reads a deck: deck_text.cpp. In `units si` the default time step is 1e-8 s.

#include "liggghts_deck.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "deck_text.h"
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

using detail::Command;
using detail::Deck;
using detail::kCouplingStyle;
using detail::kEnforce2dStyle;

// LIGGGHTS 3.8's fix styles that move particles under the forces on them.
const std::set<std::string> kIntegrators = {"nve/sphere",  "nve/asphere",       "nve",
                                            "nve/limit",   "nve/line",          "nve/superquadric",
                                            "multisphere", "multisphere/break", "rigid"};
constexpr const char* kIntegratorList =
    "nve/sphere, nve/asphere, nve, nve/limit, nve/line, nve/superquadric, multisphere, rigid";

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
  const Deck deck = readDeck(path);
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
