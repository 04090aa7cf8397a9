#pragma once
// What liggghts_deck.cpp (the static checks of a deck's text: LiggghtsEngine::checkDeck,
// LiggghtsEngine::preflight and checkRestartPath) and liggghts_engine.cpp (the same checked on
// what LIGGGHTS made of the deck) both name. Internal to lbdem_dem; no LIGGGHTS header is
// needed for it.

#include <string>
#include <vector>

namespace lbdem::coupling {
struct LiggghtsSetup;
}

namespace lbdem::coupling::detail {

inline constexpr const char* kCouplingStyle = "couple/lb/onetoone";  // the coupling fix's style
inline constexpr const char* kEnforce2dStyle = "enforce2d";

// The variables lbdem sets for every deck besides LiggghtsSetup::variables.
inline constexpr const char* kRestartingVariable = "restarting";
inline constexpr const char* kRestartFileVariable = "restart_file";
inline constexpr const char* kRunDirVariable = "run_dir";

// What the text check found (scanDeck).
struct DeckFacts {
  std::vector<std::string> warnings;  // one line each, without "lbdem: warning: "
  bool usesRunDir = false;            // the deck (or a file it includes) reads ${run_dir}
};

// The text check of setup.deck. full = false: only the structure (dimension, the coupling
// fix and enforce2d, include files), as LiggghtsEngine::checkDeck(path, dimension); full =
// true: also the integrator, the time step against the variable dt_dem, every variable the
// deck reads against those lbdem sets (setup.variables, restarting, restart_file, run_dir)
// and those it defines, and the case keys the deck ignores (warnings). Throws
// std::invalid_argument "PATH:LINE: what is wrong".
DeckFacts scanDeck(const LiggghtsSetup& setup, bool full);

// What LIGGGHTS cannot take as one file-name word in a command, "" when it can.
std::string badFileWord(const std::string& path);

}  // namespace lbdem::coupling::detail
