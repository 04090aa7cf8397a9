#pragma once
// The precision a run stores its populations in, chosen once per run (fluid.precision):
//   Double: f_i as 64-bit numbers;
//   Single: f_i - w_i, the deviation from the rest equilibrium (rho = 1, u = 0), as 32-bit
//           numbers; the update loads them into double, collides in double and rounds the
//           result back. A population differs from w_i by the flow's own small departures
//           (density changes and u of order 1e-2), so its rounding is 2^-24 of those rather than
//           of w_i: the scheme FluidX3D calls DDF shifting (Lehmann et al. 2022, Computation 10,
//           92), and the memory traffic of a node is half.

#include <string_view>

namespace lbdem::lbm {

enum class Precision { Double, Single };

inline constexpr std::string_view precisionName(Precision p) {
  return p == Precision::Single ? "single" : "double";
}

}  // namespace lbdem::lbm
