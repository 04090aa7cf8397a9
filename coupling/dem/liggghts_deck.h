#pragma once
// What liggghts_deck.cpp (the static checks of a deck's text: LiggghtsEngine::checkDeck and
// checkRestartPath) and liggghts_engine.cpp (the same checked on what LIGGGHTS made of the deck)
// both name. Internal to lbdem_dem; no LIGGGHTS header is needed for it.

namespace lbdem::coupling::detail {

inline constexpr const char* kCouplingStyle = "couple/lb/onetoone";  // the coupling fix's style
inline constexpr const char* kEnforce2dStyle = "enforce2d";

}  // namespace lbdem::coupling::detail
