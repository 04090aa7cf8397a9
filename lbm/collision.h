#pragma once
// Collision operators, chosen once per update (the update is a template on the operator) and
// applied to the nine post-streaming populations of one node.
//   BGK: single relaxation time tau (paper eq. 7).
//   TRT: two relaxation times (Ginzburg, Verhaeghe & d'Humieres 2008), omega+ = 1/tau sets the
//        viscosity and omega- follows from the magic parameter
//        Lambda = (1/omega+ - 1/2)(1/omega- - 1/2); Lambda = 3/16 puts half-way bounce-back
//        walls exactly mid-link for Poiseuille flow, whatever tau.
// Body force: Guo, Zheng & Shi (2002), u = (sum f c + F/2) / rho and the source term
//   S_i = w_i [3 (c_i - u) + 9 (c_i . u) c_i] . F, scaled by (1 - omega/2); for TRT its
//   symmetric and antisymmetric parts are scaled by (1 - omega+/2) and (1 - omega-/2).

#include "d2q9.h"

namespace lbdem::lbm {

enum class CollisionModel { Bgk, Trt };

// Zeroth and first moments of the populations, with Guo's half-force shift.
struct Moments {
  double rho, ux, uy;
};

[[gnu::always_inline]] inline Moments moments(const double (&f)[d2q9::Q], double fx = 0.0,
                                              double fy = 0.0) {
  const double rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
  const double jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8] + 0.5 * fx;
  const double jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8] + 0.5 * fy;
  const double inv = 1.0 / rho;
  return {rho, jx * inv, jy * inv};
}

struct Bgk {
  double omega;  // 1 / tau

  explicit Bgk(double tau) : omega(1.0 / tau) {}

  // In pairs (i, opposite(i)): c_-i . u = -c_i . u, so each pair's equilibrium is a shared
  // even part plus and minus an odd part (half the arithmetic of one direction at a time).
  template <bool Forced>
  [[gnu::always_inline]] void relax(double (&f)[d2q9::Q], const Moments& m, double fx,
                                    double fy) const {
    using namespace d2q9;
    const double uu = m.ux * m.ux + m.uy * m.uy;
    const double uf = m.ux * fx + m.uy * fy;
    const double sourceScale = 1.0 - 0.5 * omega;
    const double base = 1.0 - 1.5 * uu;
    f[0] += omega * (w[0] * m.rho * base - f[0]);
    if constexpr (Forced) f[0] += sourceScale * w[0] * (-3.0 * uf);
    constexpr int pairs[4] = {1, 2, 5, 6};
#pragma GCC unroll 4
    for (int k = 0; k < 4; ++k) {
      const int i = pairs[k];
      const int o = opposite[i];
      const double cu = cx[i] * m.ux + cy[i] * m.uy;
      const double wr = w[i] * m.rho;
      const double even = wr * (base + 4.5 * cu * cu);
      const double odd = wr * 3.0 * cu;
      f[i] += omega * (even + odd - f[i]);
      f[o] += omega * (even - odd - f[o]);
      if constexpr (Forced) {
        const double cf = cx[i] * fx + cy[i] * fy;
        const double sEven = sourceScale * w[i] * (9.0 * cu * cf - 3.0 * uf);
        const double sOdd = sourceScale * w[i] * 3.0 * cf;
        f[i] += sEven + sOdd;
        f[o] += sEven - sOdd;
      }
    }
  }
};

struct Trt {
  double omegaPlus;   // 1 / tau, sets the viscosity
  double omegaMinus;  // from the magic parameter

  Trt(double tau, double magic)
      : omegaPlus(1.0 / tau), omegaMinus(1.0 / (0.5 + magic / (tau - 0.5))) {}

  template <bool Forced>
  [[gnu::always_inline]] void relax(double (&f)[d2q9::Q], const Moments& m, double fx,
                                    double fy) const {
    using namespace d2q9;
    const double uu = m.ux * m.ux + m.uy * m.uy;
    const double uf = m.ux * fx + m.uy * fy;
    const double sp = 1.0 - 0.5 * omegaPlus;
    const double sm = 1.0 - 0.5 * omegaMinus;
    {
      const double feq = w[0] * m.rho * (1.0 - 1.5 * uu);
      f[0] += omegaPlus * (feq - f[0]);
      if constexpr (Forced) f[0] += sp * w[0] * (-3.0 * uf);
    }
    // Pairs (i, opposite(i)) for i = 1, 2, 5, 6.
    constexpr int pairs[4] = {1, 2, 5, 6};
#pragma GCC unroll 9
    for (int k = 0; k < 4; ++k) {
      const int i = pairs[k];
      const int o = opposite[i];
      const double cu = cx[i] * m.ux + cy[i] * m.uy;
      const double eqPlus = w[i] * m.rho * (1.0 + 4.5 * cu * cu - 1.5 * uu);
      const double eqMinus = w[i] * m.rho * 3.0 * cu;
      const double fPlus = 0.5 * (f[i] + f[o]);
      const double fMinus = 0.5 * (f[i] - f[o]);
      double dPlus = omegaPlus * (eqPlus - fPlus);
      double dMinus = omegaMinus * (eqMinus - fMinus);
      if constexpr (Forced) {
        const double cf = cx[i] * fx + cy[i] * fy;
        dPlus += sp * w[i] * (9.0 * cu * cf - 3.0 * uf);
        dMinus += sm * w[i] * 3.0 * cf;
      }
      f[i] += dPlus + dMinus;
      f[o] += dPlus - dMinus;
    }
  }
};

}  // namespace lbdem::lbm
