#include "residence_time.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <stdexcept>

namespace lbdem::coupling {

namespace {

constexpr double pi = 3.14159265358979323846;
using Complex = std::complex<double>;

// Fixed Talbot inversion of a Laplace transform (Abate & Valko 2004): with M nodes on the
// contour s(theta) = r theta (cot theta + i), r = 2 M / (5 t),
//   f(t) = (r / M) [F(r) e^{r t} / 2 + sum_k Re(e^{t s_k} F(s_k) (1 + i sigma_k))],
//   sigma = theta + (theta cot theta - 1) cot theta.
// Since r t = 2 M / 5 for every t, the contour's shape z_k = s_k / r and the weights
// e^{t s_k} (1 + i sigma_k) are the same for every t: computed once. In double precision M = 24
// leaves about 1e-9 of the peak.
constexpr int kTalbotNodes = 24;
struct TalbotContour {
  std::array<Complex, kTalbotNodes> z, weight;  // k = 0: z = 1, weight e^{r t} / 2
  TalbotContour() {
    constexpr double rt = 2.0 * kTalbotNodes / 5.0;
    z[0] = 1.0;
    weight[0] = 0.5 * std::exp(rt);
    for (int k = 1; k < kTalbotNodes; ++k) {
      const double theta = k * pi / kTalbotNodes, cot = 1.0 / std::tan(theta);
      const double sigma = theta + (theta * cot - 1.0) * cot;
      z[std::size_t(k)] = Complex(theta * cot, theta);
      weight[std::size_t(k)] = std::exp(rt * z[std::size_t(k)]) * Complex(1.0, sigma);
    }
  }
};

template <class Transform>
double talbot(const Transform& transform, double t) {
  static const TalbotContour contour;
  const double r = 2.0 * kTalbotNodes / (5.0 * t);
  double sum = 0.0;
  for (int k = 0; k < kTalbotNodes; ++k) {
    sum += (contour.weight[std::size_t(k)] * transform(r * contour.z[std::size_t(k)])).real();
  }
  return r / kTalbotNodes * sum;
}

// The residuals model(t_k; p) - e_k for parameters p in their fitted form.
using Model = std::function<double(double, const Eigen::VectorXd&)>;

ModelFit fit(const std::vector<double>& t, const std::vector<double>& e, const Model& model,
             Eigen::VectorXd p) {
  const int n = int(t.size()), m = int(p.size());
  auto residuals = [&](const Eigen::VectorXd& q) {
    Eigen::VectorXd r(n);
    for (int k = 0; k < n; ++k) r[k] = model(t[std::size_t(k)], q) - e[std::size_t(k)];
    return r;
  };
  Eigen::VectorXd r = residuals(p);
  double cost = r.squaredNorm(), lambda = 1e-3;
  ModelFit out;
  // A start where the model cannot be evaluated (its transform overflows) is no fit at all.
  for (int it = 0; it < 200 && std::isfinite(cost); ++it) {
    out.iterations = it + 1;
    Eigen::MatrixXd J(n, m);
    for (int j = 0; j < m; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(p[j]));
      Eigen::VectorXd up = p, down = p;
      up[j] += h;
      down[j] -= h;
      J.col(j) = (residuals(up) - residuals(down)) / (2.0 * h);
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd damped = A;
      damped.diagonal() += lambda * A.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = damped.ldlt().solve(-g);
      const Eigen::VectorXd trial = p + step;
      const Eigen::VectorXd rt = residuals(trial);
      const double c = rt.squaredNorm();
      if (std::isfinite(c) && c < cost) {
        const bool small = step.norm() < 1e-10 * (1.0 + p.norm()) || cost - c < 1e-15 * cost;
        p = trial;
        r = rt;
        cost = c;
        lambda = std::max(1e-12, lambda / 3.0);
        improved = true;
        if (small) out.converged = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved || out.converged) {
      out.converged = true;
      break;
    }
  }
  const double peak = *std::max_element(e.begin(), e.end());
  out.residual = std::sqrt(cost / n) / peak;
  out.tau = std::exp(p[0]);
  out.peclet = std::exp(p[1]);
  if (m == 4) {
    out.mobileFraction = 1.0 / (1.0 + std::exp(-p[2]));
    out.omega = std::exp(p[3]);
  }
  return out;
}

void checkCurve(const std::vector<double>& t, const std::vector<double>& c) {
  if (t.size() != c.size() || t.size() < 2) {
    throw std::invalid_argument("residence time: a curve needs two or more (t, c) samples");
  }
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) throw std::invalid_argument("residence time: t must increase");
  }
}

}  // namespace

ResidenceTimeMoments curveMoments(const std::vector<double>& t, const std::vector<double>& c) {
  checkCurve(t, c);
  double m0 = 0.0, m1 = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double dt = t[k] - t[k - 1];
    m0 += 0.5 * dt * (c[k] + c[k - 1]);
    m1 += 0.5 * dt * (t[k] * c[k] + t[k - 1] * c[k - 1]);
  }
  ResidenceTimeMoments m;
  m.area = m0;
  m.mean = m1 / m0;
  double m2 = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double a = t[k] - m.mean, b = t[k - 1] - m.mean;
    m2 += 0.5 * (t[k] - t[k - 1]) * (a * a * c[k] + b * b * c[k - 1]);
  }
  m.variance = m2 / m0;
  return m;
}

double advectionDispersionE(double t, double tau, double peclet) {
  if (!(t > 0.0)) return 0.0;
  return std::sqrt(peclet * tau / (4.0 * pi * t * t * t)) *
         std::exp(-peclet * (tau - t) * (tau - t) / (4.0 * tau * t));
}

double mobileImmobileE(double t, double tau, double peclet, double beta, double omega) {
  if (!(t > 0.0)) return 0.0;
  const auto transform = [&](Complex s) {
    const Complex h =
        s * (1.0 + (1.0 - beta) * omega / (omega * beta + (1.0 - beta) * beta * tau * s));
    return std::exp(0.5 * peclet * (1.0 - std::sqrt(1.0 + 4.0 * beta * tau * h / peclet)));
  };
  return talbot(transform, t);
}

ModelFit fitAdvectionDispersion(const std::vector<double>& t, const std::vector<double>& e) {
  const ResidenceTimeMoments m = curveMoments(t, e);
  Eigen::VectorXd p(2);
  p << std::log(m.mean), std::log(std::max(1e-3, 2.0 * m.mean * m.mean / m.variance));
  return fit(
      t, e,
      [](double time, const Eigen::VectorXd& q) {
        return advectionDispersionE(time, std::exp(q[0]), std::exp(q[1]));
      },
      p);
}

ModelFit fitMobileImmobile(const std::vector<double>& t, const std::vector<double>& e) {
  const ModelFit ade = fitAdvectionDispersion(t, e);
  Eigen::VectorXd p(4);
  p << std::log(ade.tau), std::log(ade.peclet), std::log(0.8 / 0.2), std::log(1.0);
  return fit(
      t, e,
      [](double time, const Eigen::VectorXd& q) {
        return mobileImmobileE(time, std::exp(q[0]), std::exp(q[1]), 1.0 / (1.0 + std::exp(-q[2])),
                               std::exp(q[3]));
      },
      p);
}

}  // namespace lbdem::coupling
