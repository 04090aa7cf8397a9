#pragma once
// A LIGGGHTS deck read as LIGGGHTS would (deck_text.cpp): its commands in order, the files it
// includes followed in place, the commands of an `if` as branch commands, and the variables a
// command reads or defines. Internal to lbdem_dem (liggghts_deck.cpp checks these commands).

#include <map>
#include <set>
#include <string>
#include <vector>

namespace lbdem::coupling::detail {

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

// The commands of the deck at path and of the files it includes (followed relative to the
// current directory, as LIGGGHTS does). Throws std::invalid_argument "PATH[:LINE]: what is
// wrong" where a file cannot be read or an include cannot be followed.
Deck readDeck(const std::string& path);

// The variables a command's text reads: ${NAME}, $X and v_NAME (also inside $(...)).
std::vector<std::string> variablesRead(const std::string& text);

// The variables a command defines (`variable NAME STYLE ...`, also among the commands of an
// if), and the first command that gives one of them a value with another style than `index`
// (which replaces a value lbdem set; an index variable does not).
void variablesDefined(const Command& c, std::set<std::string>& names,
                      std::map<std::string, const Command*>& replacing);

}  // namespace lbdem::coupling::detail
