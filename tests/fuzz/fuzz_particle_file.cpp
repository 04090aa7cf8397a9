// Fuzz target: the particle-file reader (coupling/particle_file.h, parseParticleFile).
// Input: the text of a particle file (CSV). Seeds: cases/fixed_bed_particles.csv and a few
// variants. Every disk of an accepted file has a finite centre and velocity, a positive finite
// radius and an id of its own.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "fuzz_common.h"
#include "particle_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lbdem::coupling;
  const std::string text(reinterpret_cast<const char*>(data), size);
  lbdem::fuzz::expectRefusalOnly("fuzz_particle_file", [&] {
    const auto particles = parseParticleFile(text, "/fuzz/particles.csv");
    std::set<long> ids;
    for (const Particle& p : particles) {
      lbdem::fuzz::require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.vx) &&
                               std::isfinite(p.vy) && std::isfinite(p.omega),
                           "fuzz_particle_file", "accepted a non-finite value");
      lbdem::fuzz::require(p.radius > 0 && std::isfinite(p.radius), "fuzz_particle_file",
                           "accepted a bad radius");
      lbdem::fuzz::require(ids.insert(p.id).second, "fuzz_particle_file", "accepted a repeated id");
    }
  });
  return 0;
}
