#pragma once
// What every lbdem fuzz target does with an input: the reader may refuse it with an
// InputError (the documented refusal: file, key or line, what is allowed), and must do nothing
// else. Any other exception escaping is a finding, and so is a crash, a sanitizer report or a
// hang (libFuzzer's -timeout). The targets are built twice: with libFuzzer (LBDEM_FUZZ=ON,
// Clang) and, for replaying the regression inputs without libFuzzer, with replay_main.cpp.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "case_config.h"

namespace lbdem::fuzz {

// Runs f; an InputError is fine, anything else escaping aborts (a finding).
template <class F>
void expectRefusalOnly(const char* target, F&& f) {
  try {
    f();
  } catch (const lbdem::coupling::InputError& e) {
    // The refusal must say where: a message naming the file.
    const std::string m = e.what();
    if (e.file().empty() || m.rfind(e.file(), 0) != 0) {
      std::fprintf(stderr, "%s: an InputError that does not start with its file: %s\n", target,
                   m.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: an exception other than InputError escaped: %s\n", target, e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: a non-standard exception escaped\n", target);
    std::abort();
  }
}

// A property of an accepted input that does not hold: a finding.
inline void require(bool ok, const char* target, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "%s: %s\n", target, what.c_str());
    std::abort();
  }
}

}  // namespace lbdem::fuzz
