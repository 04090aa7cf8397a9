#pragma once
// What a tracer test's breakthrough curve says of a column (issue 19): the residence time
// distribution E(t) of a pulse, its moments, and the two models leaching practice fits to it.
//
// Models (a Dirac pulse of solute flux at the inlet of a semi-infinite column, the flux-weighted
// concentration at depth L; Kreft & Zuber 1978 for the flux concentration):
// - advection-dispersion (ADE): mean time tau = L / v, Peclet number Pe = v L / D_L;
//   E(t) = sqrt(Pe tau / (4 pi t^3)) exp(-Pe (tau - t)^2 / (4 tau t)), variance 2 tau^2 / Pe.
// - mobile-immobile (MIM; Coats & Smith 1964, van Genuchten & Wierenga 1976): the mobile
//   fraction beta = theta_m / theta of the liquid flows and disperses, the rest exchanges with it
//   at the rate alpha (C_m - C_im); omega = alpha L / q. Laplace transform (s in 1/s)
//   G(s) = exp((Pe / 2)(1 - sqrt(1 + 4 beta tau h(s) / Pe))),
//   h(s) = s (1 + (1 - beta) omega / (omega beta + (1 - beta) beta tau s)),
//   with tau = L theta / q the mean time of the whole liquid (hydraulic residence time) and
//   Pe = v_m L / D_m of the mobile part; beta = 1 is the ADE. E(t) by Talbot's inversion.
// All times in seconds.

#include <vector>

namespace lbdem::coupling {

struct ResidenceTimeMoments {
  double area = 0.0;      // integral of the curve (for E(t): 1)
  double mean = 0.0;      // mean residence time [s]
  double variance = 0.0;  // [s^2]
};

// Moments of a sampled curve c(t) (trapezoidal rule; t increasing, at least two samples).
ResidenceTimeMoments curveMoments(const std::vector<double>& t, const std::vector<double>& c);

double advectionDispersionE(double t, double tau, double peclet);
double mobileImmobileE(double t, double tau, double peclet, double mobileFraction, double omega);

struct ModelFit {
  double tau = 0.0, peclet = 0.0;
  double mobileFraction = 1.0, omega = 0.0;  // 1 and 0 for the ADE
  // Root mean square of (model - data) over the samples, divided by the data's largest value.
  double residual = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Least-squares fits to a sampled E(t) (Levenberg-Marquardt on the logarithms of the positive
// parameters and the logit of beta, started from the moments).
ModelFit fitAdvectionDispersion(const std::vector<double>& t, const std::vector<double>& e);
ModelFit fitMobileImmobile(const std::vector<double>& t, const std::vector<double>& e);

}  // namespace lbdem::coupling
