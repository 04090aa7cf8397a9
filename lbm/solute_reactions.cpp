// The solute lattice's reactions at fluid nodes (advection_diffusion.h, setSinks and
// setSources): first-order sinks and fixed sources, applied to the stored populations at the
// start of each step and counted as the populations store them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "advection_diffusion.h"

namespace lbdem::lbm {

namespace {

// Compensated (Kahan) addition: totals over many steps keep the round-off of one.
void addCompensated(double& total, double& lost, double value) {
  const double y = value - lost, t = total + y;
  lost = (t - total) - y;
  total = t;
}

// Throws std::invalid_argument, naming `who`, the node and the rate, for a node outside the
// block, solid or listed twice, or a rate that is not finite, negative or above `most`.
void checkReactions(const char* who, const std::vector<NodeRate>& list,
                    const std::vector<std::uint8_t>& solid, double most) {
  std::vector<std::uint8_t> seen(solid.size(), 0);
  for (const NodeRate& r : list) {
    auto refuse = [&](const std::string& why) {
      throw std::invalid_argument(std::string("AdvectionDiffusion::") + who + ": node " +
                                  std::to_string(r.node) + " " + why);
    };
    if (r.node >= solid.size()) refuse("is outside the block");
    if (solid[r.node]) refuse("is solid");
    if (seen[r.node]++) refuse("is listed twice");
    if (!std::isfinite(r.rate) || r.rate < 0.0 || r.rate > most) {
      refuse("has rate " + std::to_string(r.rate) +
             (std::isinf(most) ? ", negative or not finite" : ", not in [0, 1/2] per step"));
    }
  }
}

}  // namespace

template <class L>
void AdvectionDiffusion<L>::setSinks(std::vector<NodeRate> sinks) {
  checkReactions("setSinks", sinks, solid_, 0.5);
  sinks_ = std::move(sinks);
  consumed_.assign(sinks_.size(), 0.0);
}

template <class L>
void AdvectionDiffusion<L>::setSources(std::vector<NodeRate> sources) {
  checkReactions("setSources", sources, solid_, std::numeric_limits<double>::infinity());
  sources_ = std::move(sources);
}

template <class L>
void AdvectionDiffusion<L>::react() {
  if (sinks_.empty() && sources_.empty()) return;
  if (precision_ == Precision::Single) {
    reactStored<float>();
  } else {
    reactStored<double>();
  }
}

// Sinks, then sources, node by node in the order of the lists (the same sums on any team):
// g_i -= w_i rate C at a sink, g_i += w_i rate at a source, each population rounded to S as it
// is stored, and what each took or added counted from the stored values.
template <class L>
template <class S>
void AdvectionDiffusion<L>::reactStored() {
  S* g = stored<S>();
  double took = 0.0, added = 0.0;
  for (std::size_t k = 0; k < sinks_.size(); ++k) {
    const std::size_t at = this->at(sinks_[k].node);
    double c = 0.0;
    for (int i = 0; i < Q; ++i) c += double(g[std::size_t(i) * plane_ + at]);
    const double removed = sinks_[k].rate * c;
    double change = 0.0;
    for (int i = 0; i < Q; ++i) {
      S& value = g[std::size_t(i) * plane_ + at];
      const double before = double(value);
      value = S(before - L::w[std::size_t(i)] * removed);
      change += before - double(value);
    }
    consumed_[k] = change;
    took += change;
  }
  for (const NodeRate& source : sources_) {
    const std::size_t at = this->at(source.node);
    for (int i = 0; i < Q; ++i) {
      S& value = g[std::size_t(i) * plane_ + at];
      const double before = double(value);
      value = S(before + L::w[std::size_t(i)] * source.rate);
      added += double(value) - before;
    }
  }
  addCompensated(reacted_, reactedLost_, took);
  addCompensated(released_, releasedLost_, added);
}

template <class L>
void AdvectionDiffusion<L>::restoreReactionCounts(const std::array<double, 4>& counts) {
  reacted_ = counts[0];
  released_ = counts[1];
  reactedLost_ = counts[2];
  releasedLost_ = counts[3];
}

#define LBDEM_SOLUTE_REACTIONS(L)                                         \
  template void AdvectionDiffusion<L>::setSinks(std::vector<NodeRate>);   \
  template void AdvectionDiffusion<L>::setSources(std::vector<NodeRate>); \
  template void AdvectionDiffusion<L>::react();                           \
  template void AdvectionDiffusion<L>::restoreReactionCounts(const std::array<double, 4>&);
LBDEM_SOLUTE_REACTIONS(D2Q5)
LBDEM_SOLUTE_REACTIONS(D3Q7)
#undef LBDEM_SOLUTE_REACTIONS

}  // namespace lbdem::lbm
