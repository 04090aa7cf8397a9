// Reading a LIGGGHTS deck into commands (deck_text.h): the lines of a file and of the files it
// includes, continuations joined, comments stripped, words split as LIGGGHTS splits them, and
// the variables each command reads or defines. No check of the deck is made here beyond what
// reading it needs (liggghts_deck.cpp makes them).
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

#include "deck_text.h"

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace lbdem::coupling::detail {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxIncludeDepth = 16;
constexpr std::uintmax_t kMaxDeckBytes = std::uintmax_t(16) << 20;  // per file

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

}  // namespace

Deck readDeck(const std::string& path) {
  Deck deck;
  readFile(path, fs::path(path).parent_path().string(), 0, deck, true);
  return deck;
}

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

}  // namespace lbdem::coupling::detail
