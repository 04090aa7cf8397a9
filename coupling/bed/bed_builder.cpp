#include "bed_builder.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "engine_factory.h"
#include "image_packing.h"
#include "mpi_text.h"
#include "packing.h"
#include "particle_exchange.h"
#include "particle_file.h"
#include "stack_packing.h"
#include "voxel_bed.h"

namespace lbdem::coupling {

namespace {

// Which axes of the domain are periodic (false beyond its dimension).
std::array<bool, 3> periodicAxes(const CaseConfig& config) {
  std::array<bool, 3> periodic{false, false, false};
  for (int a = 0; a < config.domain.dimension; ++a)
    periodic[a] = config.sides[2 * a].type == lbm::BoundaryType::Periodic;
  return periodic;
}

ImagePackingOptions imageOptions(const CaseConfig::Packing& pk) {
  ImagePackingOptions o;
  o.image = pk.image;
  o.pixelSize = pk.pixelSize;
  o.threshold = pk.threshold;
  o.solidIsDark = pk.solidIsDark;
  o.method = pk.method;
  return o;
}

// The disks of the section's image (2D) or the spheres of the image stack (3D).
ImagePacking packingFromCaseImage(const CaseConfig& config) {
  const ImagePackingOptions o = imageOptions(config.packing);
  return config.domain.threeD() ? packingFromStack(o) : packingFromImage(o);
}

// Radii grown at fixed centres reach through the walls: each particle is moved in along the
// normal of each wall it crosses (the box's faces that are not periodic, the column's wall), until
// it touches it; the ids of those moved join `moved`. A particle grown wider than the box or the
// cylinder is refused (packing.target_porosity).
void moveInside(const CaseConfig& config, std::vector<Particle>& bed, std::set<long>& moved) {
  const auto& d = config.domain;
  const bool threeD = d.threeD();
  const double extent[3] = {d.width, d.height, d.depth};
  const char* keys[3] = {"width", "height", "depth"};
  for (Particle& q : bed) {
    double* c[3] = {&q.x, &q.y, &q.z};
    bool shifted = false;
    for (int a = 0; a < (threeD ? 3 : 2); ++a) {
      if (config.sides[2 * a].type == lbm::BoundaryType::Periodic) continue;
      if (2.0 * q.radius > extent[a]) {
        throw InputError(
            config.sourceFile, "packing.target_porosity",
            fmt::format("{}: grown to reach it, particle {} is {:.4g} m across, wider than the "
                        "domain ({} = {} m)",
                        *config.packing.targetPorosity, q.id, 2.0 * q.radius, keys[a], extent[a]));
      }
      const double inside = std::clamp(*c[a], q.radius, extent[a] - q.radius);
      shifted = shifted || inside != *c[a];
      *c[a] = inside;
    }
    if (threeD && d.cylinderDiameter) {
      const double R = 0.5 * *d.cylinderDiameter;
      if (q.radius > R) {
        throw InputError(
            config.sourceFile, "packing.target_porosity",
            fmt::format("{}: grown to reach it, particle {} is {:.4g} m across, wider than the "
                        "column (domain.cylinder_diameter = {} m)",
                        *config.packing.targetPorosity, q.id, 2.0 * q.radius, *d.cylinderDiameter));
      }
      const double px = q.x - 0.5 * d.width, py = q.y - 0.5 * d.height;
      const double off = std::hypot(px, py);
      if (off + q.radius > R) {
        const double k = (R - q.radius) / off;
        q.x = 0.5 * d.width + k * px;
        q.y = 0.5 * d.height + k * py;
        shifted = true;
      }
    }
    if (shifted) moved.insert(q.id);
  }
}

}  // namespace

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

BedShape bedShape(const CaseConfig& config, const std::vector<Particle>& bed) {
  BedShape s;
  if (bed.empty()) return s;
  const double rh = config.particles.hydraulicRadiusRatio;
  const bool threeD = config.domain.threeD();
  s.low = {bed[0].x, bed[0].y, bed[0].z};
  s.high = s.low;
  for (const Particle& q : bed) {
    const double r = rh * q.radius;
    s.solid += threeD ? 4.0 / 3.0 * M_PI * r * r * r : M_PI * r * r;
    s.meanRadius += r / double(bed.size());
    s.low = {std::min(s.low[0], q.x - r), std::min(s.low[1], q.y - r), std::min(s.low[2], q.z - r)};
    s.high = {std::max(s.high[0], q.x + r), std::max(s.high[1], q.y + r),
              std::max(s.high[2], q.z + r)};
  }
  return s;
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

namespace {

// A particle file with its header and no particle: a bed of nothing, most likely a file cut short.
void refuseEmpty(const std::vector<Particle>& bed, const std::string& file) {
  if (!bed.empty()) return;
  throw InputError(file, "",
                   "the particle file has a header and no particles (a bed of none: is it "
                   "complete?); a case without particles names no particle file");
}

}  // namespace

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

std::vector<Particle> readBed(const CaseConfig& config, std::vector<std::string>* warnings,
                              std::uint64_t* stackVoxels) {
  const auto add = [&](std::vector<std::string> w) {
    if (warnings) warnings->insert(warnings->end(), w.begin(), w.end());
  };
  const auto& pk = config.packing;
  if (pk.source == PackingSource::Liggghts) add(checkDeck(config, pk.deck, "packing.deck"));
  if (pk.source == PackingSource::File) {
    const std::vector<Particle> packed = readParticleFile(pk.file, config.domain.dimension);
    refuseEmpty(packed, pk.file);
    checkBed(config, packed, pk.file);
    checkClumps(config, packed, pk.file);
    add(checkOverlaps(config, packed, pk.file));
  }
  if (pk.source == PackingSource::Image) {
    const std::vector<Particle> found = packingFromCaseImage(config).particles;
    if (found.empty())
      throw InputError(config.sourceFile, "packing.image",
                       fmt::format("{}: no particle found in the image", pk.image));
    // As makePacking checks the bed it makes (check refuses what run would); a target
    // porosity changes the radii first.
    if (!pk.targetPorosity) checkBed(config, found, pk.image, 0.05);
  }
  if (pk.source == PackingSource::Voxels) {
    const VoxelBed voxels = readVoxelBed(config);
    add(voxels.warnings);
    if (stackVoxels) *stackVoxels = voxels.solid.size();
  }
  if (!config.dem.deck.empty()) add(checkDeck(config, config.dem.deck, "dem.deck"));
  if (config.particles.file.empty()) return {};
  std::vector<Particle> bed = readParticleFile(config.particles.file, config.domain.dimension);
  refuseEmpty(bed, config.particles.file);
  checkBed(config, bed, config.particles.file);
  checkClumps(config, bed, config.particles.file);
  add(checkOverlaps(config, bed, config.particles.file));
  checkPrescribedMotion(config, bed, config.particles.file);
  return bed;
}

double bedPorosityOf(const CaseConfig& config, const std::vector<Particle>& bed,
                     double radiusFactor) {
  const auto& d = config.domain;
  return d.threeD()
             ? bedPorosity3D(bed, radiusFactor, d.width, d.height, d.depth, d.cylinderDiameter)
             : bedPorosity(bed, radiusFactor, d.width, d.height);
}

std::vector<Particle> makePacking(const CaseConfig& config, MPI_Comm comm,
                                  const std::filesystem::path& outDir, PackingReport& report,
                                  std::unique_ptr<LiggghtsEngine>* keep) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto& pk = config.packing;
  const auto& d = config.domain;
  const double rh = config.particles.hydraulicRadiusRatio;
  const auto porosity = [&](const std::vector<Particle>& bed, double factor) {
    return bedPorosityOf(config, bed, factor);
  };
  std::vector<Particle> bed;
  std::unique_ptr<LiggghtsEngine> pour;
  if (pk.source == PackingSource::Liggghts) {
    pour = makePourEngine(config, comm, outDir);
    bed = gatherBed(*pour, comm);
  } else if (pk.source == PackingSource::File) {
    bed = readParticleFile(pk.file, config.domain.dimension);
  } else {
    const ImagePacking image = packingFromCaseImage(config);
    for (const auto& w : image.warnings)
      if (isRoot(comm)) fmt::print(stderr, "lbdem: warning: {}\n", w);
    bed = image.particles;
  }
  if (bed.empty()) throw InputError(config.sourceFile, "packing", "the packing has no particles");

  report = {};
  const double factor = pk.porosityOf == PorosityOf::Hydraulic ? rh : 1.0;
  if (pk.targetPorosity) {
    // Growing radii make the bed swell as the DEM pushes the particles apart, so a few rounds
    // are needed; each round closes most of the gap. relax_time = 0 grows them at their
    // centres, overlapping (the paper alters its particle sizes so), in one round.
    const std::size_t count = bed.size();
    std::set<long> moved;  // the ids of the particles moved in clear of the walls
    for (int it = 0; it < kPorosityRounds; ++it) {
      const double n = porosity(bed, factor);
      if (std::abs(n - *pk.targetPorosity) < kPorosityTolerance) break;
      const double s = porosityScale(n, *pk.targetPorosity, d.dimension);
      report.scale *= s;
      ++report.iterations;
      if (!(pour && s > 1.0 && pk.relaxTime > 0)) {
        for (Particle& q : bed) q.radius *= s;
        if (s > 1.0) moveInside(config, bed, moved);
        continue;
      }
      // Grown by at most kGrowthStep of the radius at a time, each step relaxed for its share of
      // relax_time: a sudden overlap of several % of a radius makes the contact forces throw
      // particles out of the box.
      const int parts = std::max(1, int(std::ceil(std::log(s) / std::log1p(kGrowthStep))));
      const int steps = std::max(1, int(std::lround(pk.relaxTime / parts / config.dem.dt)));
      const std::vector<Particle> before = bed;
      for (int part = 1; part <= parts; ++part) {
        const double grown = std::pow(s, double(part) / parts);
        for (const Particle& q : before) {
          pour->command(fmt::format("set atom {} diameter {:.17g} density {:.17g}", q.id,
                                    2.0 * q.radius * grown, config.dem.density));
        }
        pour->advance(steps);
      }
      bed = gatherBed(*pour, comm);
      if (bed.size() != count) {
        throw InputError(
            config.sourceFile, "packing.target_porosity",
            fmt::format("{}: growing the radii by {:.4f} to reach it, the DEM pushed {} of the {} "
                        "particles out of the domain; set packing.relax_time = 0 to grow them "
                        "at their centres instead (overlapping, as the fluid then sees them)",
                        *pk.targetPorosity, report.scale, count - bed.size(), count));
      }
    }
    report.reached = std::abs(porosity(bed, factor) - *pk.targetPorosity) < kPorosityTolerance;
    report.movedInside = moved.size();
  }
  for (Particle& q : bed) q.vx = q.vy = q.vz = q.omega = q.omegaX = q.omegaY = 0.0;
  if (keep && pour) {
    // The atoms where the bed is (radii scaled at their centres, some moved in from the walls),
    // at rest.
    const bool threeD = config.domain.threeD();
    for (const Particle& q : bed) {
      pour->command(fmt::format(
          "set atom {} x {:.17g} y {:.17g}{} diameter {:.17g} density {:.17g} vx 0 vy 0{}", q.id,
          q.x, q.y, threeD ? fmt::format(" z {:.17g}", q.z) : std::string(), 2.0 * q.radius,
          config.dem.density, threeD ? " vz 0 omegax 0 omegay 0 omegaz 0" : " omegaz 0"));
    }
    // No spatial sorting of the atoms: LIGGGHTS 3.8 sizes its bins from the neighbour cutoff,
    // which it finds to be 0 once the settling deletes particles (\"Atom sorting has bin size =
    // 0.0\"); a bed of thousands of particles does not need it.
    pour->command(kSettleNoSorting);
    pour->advance(0);
    *keep = std::move(pour);
  }
  pour.reset();
  report.count = bed.size();
  report.porosityContact = porosity(bed, 1.0);
  report.porosityHydraulic = porosity(bed, rh);
  // The union's, overlaps counted once: what the fluid sees of a bed grown at its centres.
  {
    const std::array<bool, 3> periodic = periodicAxes(config);
    const std::array<double, 3> extent = {d.width, d.height, d.depth};
    const double spacing = d.dx / (d.threeD() ? kUnionSamples3D : kUnionSamples2D);
    report.unionContact =
        unionPorosity(bed, 1.0, d.dimension, extent, d.cylinderDiameter, periodic, spacing);
    report.unionHydraulic =
        unionPorosity(bed, rh, d.dimension, extent, d.cylinderDiameter, periodic, spacing);
  }
  if (isRoot(comm)) {
    writeParticleFile((outDir / "packing.csv").string(), bed, config.domain.dimension);
    fmt::print(
        "packing: {} {}, porosity {:.4f} of the contact radii, {:.4f} seen by the fluid "
        "(R_h = {}); of their union (overlaps counted once) {:.4f} and {:.4f}{}{}\n",
        bed.size(), d.threeD() ? "spheres" : "disks", report.porosityContact,
        report.porosityHydraulic, rh, report.unionContact, report.unionHydraulic,
        report.movedInside ? fmt::format(", {} of them moved in clear of the walls after growing",
                                         report.movedInside)
                           : std::string(),
        pk.targetPorosity ? fmt::format(", target {:.4f} ({}), radii scaled by {:.4f}",
                                        *pk.targetPorosity, choiceName(pk.porosityOf), report.scale)
                          : std::string());
    if (pk.targetPorosity && !report.reached) {
      fmt::print(stderr,
                 "lbdem: warning: packing.target_porosity = {}: not reached in {} rounds; the "
                 "particles, pushed apart by the DEM after each growth, pack no denser than "
                 "{:.4f} (packing.relax_time = 0 grows them at their centres)\n",
                 *pk.targetPorosity, kPorosityRounds,
                 pk.porosityOf == PorosityOf::Hydraulic ? report.porosityHydraulic
                                                        : report.porosityContact);
    }
  }
  // A settled bed presses into the walls by its contact deformation (a few % of a radius); radii
  // grown at their centres were moved in clear of them (moveInside).
  checkBed(config, bed, (outDir / "packing.csv").string(), 0.05);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return bed;
}

}  // namespace lbdem::coupling
