// The checks of a bed before a run (bed_builder.h): particles inside the domain and clear of its
// walls, their overlaps, a prescribed motion over the run, and clumps that hold together.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bed_builder.h"

namespace lbdem::coupling {

void checkBed(const CaseConfig& config, const std::vector<Particle>& bed, const std::string& source,
              double wallOverlap) {
  const auto& dom = config.domain;
  const bool threeD = dom.threeD();
  const double dx = dom.dx;
  const double extent[3] = {dom.width, dom.height, threeD ? dom.depth : 0.0};
  const std::array<bool, 3> periodic = periodicAxes(config);
  const double rh = config.particles.hydraulicRadiusRatio;
  const char* shape = threeD ? "sphere" : "disk";
  for (const Particle& q : bed) {
    const std::string where = fmt::format("particle {}", q.id);
    const double centre[3] = {q.x, q.y, q.z};
    const std::string at =
        threeD ? fmt::format("({}, {}, {})", q.x, q.y, q.z) : fmt::format("({}, {})", q.x, q.y);
    for (int a = 0; a < (threeD ? 3 : 2); ++a) {
      if (centre[a] < 0 || centre[a] > extent[a]) {
        throw InputError(
            source, where,
            threeD
                ? fmt::format("centre {} m lies outside the domain [0, {}] x [0, {}] x [0, {}] m",
                              at, extent[0], extent[1], extent[2])
                : fmt::format("centre {} m lies outside the domain [0, {}] x [0, {}] m", at,
                              extent[0], extent[1]));
      }
    }
    const double r = (1.0 - wallOverlap) * q.radius;
    for (int a = 0; a < (threeD ? 3 : 2); ++a) {
      if (!periodic[a] && (centre[a] - r < 0 || centre[a] + r > extent[a])) {
        throw InputError(source, where,
                         fmt::format("the {} at {} m of radius {} m overlaps a wall of the domain",
                                     shape, at, q.radius));
      }
    }
    // The column's wall (3D): the solid outside a cylinder along z about the box's axis. A
    // sphere must lie inside it, clear of it but for the same wallOverlap as the box's walls.
    if (threeD && dom.cylinderDiameter) {
      const double R = 0.5 * *dom.cylinderDiameter;
      const double off = std::hypot(q.x - 0.5 * dom.width, q.y - 0.5 * dom.height);
      if (off + r > R) {
        throw InputError(
            source, where,
            fmt::format("the sphere at {} m of radius {} m is {} the column's wall "
                        "(domain.cylinder_diameter = {} m about x = {}, y = {} m: its centre "
                        "lies {:.4g} m off the axis, at most {:.4g} m for this radius)",
                        at, q.radius, off >= R + q.radius ? "wholly outside" : "cut by",
                        *dom.cylinderDiameter, 0.5 * dom.width, 0.5 * dom.height, off,
                        std::max(0.0, R - r)));
      }
    }
    if (2.0 * rh * q.radius < 2.0 * dx) {
      throw InputError(source, where,
                       fmt::format("the fluid sees a {} of diameter {:.4g} m (R_h = {} times "
                                   "the radius {} m), under 2 lattice cells of {} m; refine "
                                   "domain.dx",
                                   shape, 2.0 * rh * q.radius, rh, q.radius, dx));
    }
    const double speed = std::sqrt(q.vx * q.vx + q.vy * q.vy + q.vz * q.vz);
    const double spin = std::sqrt(q.omega * q.omega + q.omegaX * q.omegaX + q.omegaY * q.omegaY);
    const double lu = config.units.velocityToLattice(speed + spin * q.radius);
    if (lu > 0.3) {
      throw InputError(source, where,
                       fmt::format("its surface speed is {:.3g} in lattice units, above 0.3", lu));
    }
  }
}

namespace {

// The run's simulated time as the run counts it: run.end_time's steps, at most run.max_steps.
double runDuration(const CaseConfig& config) {
  const double dt = config.units.dt();
  double steps = double(config.run.maxSteps);
  if (config.run.endTime) steps = std::min(steps, std::ceil(*config.run.endTime / dt - 1e-9));
  return steps * dt;
}

// The first t in [0, T] at which |d + v t| <= s (a, b, c of |d + v t|^2 - s^2), or -1 if none.
double firstWithin(const double d[3], const double v[3], double s, double T) {
  double a = 0, b = 0, c = -s * s;
  for (int k = 0; k < 3; ++k) {
    a += v[k] * v[k];
    b += 2.0 * d[k] * v[k];
    c += d[k] * d[k];
  }
  if (c <= 0) return 0.0;
  if (!(a > 0)) return -1.0;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0) return -1.0;
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);  // the earlier root: entering
  return t >= 0 && t <= T ? t : -1.0;
}

}  // namespace

void checkPrescribedMotion(const CaseConfig& config, const std::vector<Particle>& bed,
                           const std::string& source) {
  if (config.particles.motion != ParticleMotion::Prescribed || !config.dem.deck.empty() ||
      config.packing.source != PackingSource::None)
    return;
  const auto& dom = config.domain;
  const bool threeD = dom.threeD();
  const int dims = threeD ? 3 : 2;
  const double T = runDuration(config);
  const double extent[3] = {dom.width, dom.height, threeD ? dom.depth : 0.0};
  const char* axes = "xyz";
  const std::array<bool, 3> periodic = periodicAxes(config);
  const std::string horizon =
      config.run.endTime && runDuration(config) >= *config.run.endTime - config.units.dt()
          ? fmt::format("run.end_time = {} s", *config.run.endTime)
          : fmt::format("run.max_steps = {} steps of {:.6g} s", config.run.maxSteps,
                        config.units.dt());
  const auto velocityText = [&](const Particle& q) {
    return vectorText(dom.dimension, {q.vx, q.vy, q.vz});
  };
  // Each particle against the walls: along each axis that is not periodic, and the cylinder.
  for (const Particle& q : bed) {
    const double c[3] = {q.x, q.y, q.z}, v[3] = {q.vx, q.vy, threeD ? q.vz : 0.0};
    double first = -1.0;
    std::string wall;
    for (int a = 0; a < dims; ++a) {
      if (periodic[a] || v[a] == 0.0) continue;
      const double stop = v[a] > 0 ? extent[a] - q.radius : q.radius;
      const double t = (stop - c[a]) / v[a];
      if (t <= T && (first < 0 || t < first)) {
        first = std::max(0.0, t);
        wall = fmt::format("the wall at {} = {} m", axes[a], v[a] > 0 ? extent[a] : 0.0);
      }
    }
    if (threeD && dom.cylinderDiameter && (v[0] != 0.0 || v[1] != 0.0)) {
      // Outside the circle of radius R - r about the axis: the root where it leaves.
      const double R = 0.5 * *dom.cylinderDiameter - q.radius;
      const double px = q.x - 0.5 * dom.width, py = q.y - 0.5 * dom.height;
      const double a = v[0] * v[0] + v[1] * v[1], b = 2.0 * (px * v[0] + py * v[1]),
                   cc = px * px + py * py - R * R;
      const double disc = b * b - 4.0 * a * cc;
      const double t = disc >= 0 ? (-b + std::sqrt(disc)) / (2.0 * a) : 0.0;
      if (t <= T && (first < 0 || t < first)) {
        first = std::max(0.0, t);
        wall = fmt::format("the column's wall (domain.cylinder_diameter = {} m)",
                           *dom.cylinderDiameter);
      }
    }
    if (first >= 0) {
      throw InputError(
          source, fmt::format("particle {}", q.id),
          fmt::format("moving as prescribed at {} m/s (particles.motion = \"prescribed\"), the "
                      "{} of radius {} m reaches {} at t = {:.4g} s, within the run ({}): "
                      "every particle must stay clear of the walls",
                      velocityText(q), threeD ? "sphere" : "disk", q.radius, wall, first, horizon));
    }
  }
  // Each pair whose velocities differ: the first time the nearest images overlap by more than
  // kMaxOverlap of the smaller radius. On a periodic axis the separation runs over [d, d + v T]
  // and every image shift k L that brings it within reach is tried.
  double worstT = -1.0;
  const Particle *worstA = nullptr, *worstB = nullptr;
  constexpr long kMaxImages = 4096;  // per pair; beyond it (a pair lapping the box) unchecked
  for (std::size_t i = 0; i < bed.size(); ++i) {
    for (std::size_t j = i + 1; j < bed.size(); ++j) {
      const Particle &a = bed[i], &b = bed[j];
      const double v[3] = {b.vx - a.vx, b.vy - a.vy, threeD ? b.vz - a.vz : 0.0};
      if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) continue;
      const double d0[3] = {b.x - a.x, b.y - a.y, threeD ? b.z - a.z : 0.0};
      const double s = a.radius + b.radius - kMaxOverlap * std::min(a.radius, b.radius);
      long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, combos = 1;
      for (int k = 0; k < dims; ++k) {
        if (!periodic[k]) continue;
        const double L = extent[k];
        const double low = std::min(d0[k], d0[k] + v[k] * T),
                     high = std::max(d0[k], d0[k] + v[k] * T);
        lo[k] = long(std::ceil((-s - high) / L));
        hi[k] = long(std::floor((s - low) / L));
        combos *= std::max(0L, hi[k] - lo[k] + 1);
      }
      if (combos == 0 || combos > kMaxImages) continue;
      for (long kx = lo[0]; kx <= hi[0]; ++kx) {
        for (long ky = lo[1]; ky <= hi[1]; ++ky) {
          for (long kz = lo[2]; kz <= hi[2]; ++kz) {
            const double d[3] = {d0[0] + double(kx) * extent[0], d0[1] + double(ky) * extent[1],
                                 d0[2] + double(kz) * extent[2]};
            const double t = firstWithin(d, v, s, T);
            if (t >= 0 && (worstT < 0 || t < worstT)) {
              worstT = t;
              worstA = &a;
              worstB = &b;
            }
          }
        }
      }
    }
  }
  if (worstT >= 0) {
    throw InputError(
        source,
        fmt::format("particles {} and {}", std::min(worstA->id, worstB->id),
                    std::max(worstA->id, worstB->id)),
        fmt::format("moving as prescribed (particles.motion = \"prescribed\", at {} and {} m/s), "
                    "the {} overlap by more than {} of the smaller radius at t = {:.4g} s, "
                    "within the run ({}); without a dem.deck nothing keeps them apart",
                    velocityText(*worstA), velocityText(*worstB), threeD ? "spheres" : "disks",
                    kMaxOverlap, worstT, horizon));
  }
}

std::vector<std::string> checkOverlaps(const CaseConfig& config, const std::vector<Particle>& bed,
                                       const std::string& source) {
  // Sweep along x: a pair can overlap only within r_i + r_max. On a periodic axis a pair is
  // measured between its nearest images: along x the sweep runs on past the face x = width to the
  // first particles again, and each pair is counted from the end whose forward separation is the
  // nearest image's.
  const auto& dom = config.domain;
  const double extent[3] = {dom.width, dom.height, dom.depth};
  const std::array<bool, 3> periodic = periodicAxes(config);
  const auto nearest = [&](double d, int a) {
    return periodic[a] ? d - extent[a] * std::round(d / extent[a]) : d;
  };
  std::vector<std::size_t> order(bed.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return bed[a].x < bed[b].x; });
  double rMax = 0;
  for (const Particle& q : bed) rMax = std::max(rMax, q.radius);
  std::size_t pairs = 0;
  double worst = 0;
  const Particle *worstA = nullptr, *worstB = nullptr;
  const std::size_t n = order.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Particle& a = bed[order[i]];
    for (std::size_t step = 1; step < n; ++step) {
      const bool wrapped = i + step >= n;
      if (wrapped && !periodic[0]) break;
      const std::size_t j = (i + step) % n;
      const Particle& b = bed[order[j]];
      const double forward = b.x - a.x + (wrapped ? extent[0] : 0.0);
      if (forward >= a.radius + rMax) break;
      if (periodic[0]) {
        const double back = extent[0] - forward;
        if (back < forward || (back == forward && j < i)) continue;  // counted from b
      }
      if (a.clump >= 0 && a.clump == b.clump) continue;  // one body: its spheres overlap
      const double gap =
          a.radius + b.radius - std::hypot(forward, nearest(b.y - a.y, 1), nearest(b.z - a.z, 2));
      if (!(gap > 0)) continue;
      ++pairs;
      const double fraction = gap / std::min(a.radius, b.radius);
      if (fraction > worst) {
        worst = fraction;
        worstA = &a;
        worstB = &b;
      }
    }
  }
  if (pairs == 0) return {};
  const bool dem = !config.dem.deck.empty();
  const char* kinds = config.domain.threeD() ? "spheres" : "disks";
  const std::string ids = fmt::format("particles {} and {}", std::min(worstA->id, worstB->id),
                                      std::max(worstA->id, worstB->id));
  if (!dem && worst > kMaxOverlap) {
    throw InputError(
        source, ids,
        fmt::format("the {} overlap by {:.3g} of the smaller radius ({} pair(s) of {} "
                    "overlap); without a dem.deck nothing pushes them apart, and at most {} of "
                    "the smaller radius is accepted",
                    kinds, worst, pairs, kinds, kMaxOverlap));
  }
  return {
      fmt::format("{}: {} pair(s) of {} overlap, the most by {:.3g} of the smaller radius "
                  "({}){}",
                  source, pairs, kinds, worst, ids,
                  dem ? "; the DEM will push them apart"
                      : "; without a dem.deck they stay so (the fluid sees their union)")};
}

void checkClumps(const CaseConfig& config, const std::vector<Particle>& bed,
                 const std::string& source) {
  std::map<long, std::vector<const Particle*>> clumps;
  for (const Particle& q : bed)
    if (q.clump >= 0) clumps[q.clump].push_back(&q);
  if (clumps.empty()) return;
  if (!config.dem.deck.empty())
    throw InputError(source, "clump",
                     "clumps are rigid bodies of the fluid's alone here: a DEM deck moves each "
                     "sphere on its own (give the clumps with particles.motion = \"fixed\" or "
                     "\"prescribed\", no dem.deck)");
  for (const auto& [id, parts] : clumps) {
    // Connected: the spheres that touch or overlap, joined until none is left apart.
    std::vector<int> group(parts.size());
    for (std::size_t k = 0; k < parts.size(); ++k) group[k] = int(k);
    const std::function<int(int)> root = [&](int k) {
      return group[std::size_t(k)] == k ? k : group[std::size_t(k)] = root(group[std::size_t(k)]);
    };
    for (std::size_t i = 0; i < parts.size(); ++i)
      for (std::size_t j = i + 1; j < parts.size(); ++j) {
        const Particle &a = *parts[i], &b = *parts[j];
        const double d = std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                                   (a.z - b.z) * (a.z - b.z));
        if (d <= (a.radius + b.radius) * (1.0 + 1e-9))
          group[std::size_t(root(int(i)))] = root(int(j));
      }
    for (std::size_t k = 1; k < parts.size(); ++k) {
      if (root(int(k)) != root(0))
        throw InputError(source, "clump",
                         fmt::format("clump {} is in pieces: particle {} touches none of the "
                                     "spheres of particle {}'s part (a clump's spheres must "
                                     "touch or overlap)",
                                     id, parts[k]->id, parts[0]->id));
    }
    if (config.particles.motion == ParticleMotion::Prescribed) {
      for (const Particle* q : parts) {
        const Particle& f = *parts[0];
        if (q->vx != f.vx || q->vy != f.vy || q->vz != f.vz || q->omega != 0.0 ||
            q->omegaX != 0.0 || q->omegaY != 0.0)
          throw InputError(source, "clump",
                           fmt::format("clump {}: a prescribed clump translates as one body: "
                                       "particle {} moves otherwise than particle {} (the same "
                                       "velocity for all its spheres, no rotation)",
                                       id, q->id, f.id));
      }
    }
  }
}

}  // namespace lbdem::coupling
