#pragma once
// What validate() (case_validate.cpp) calls across files: the checks of an inlet's side
// (case_validate_sides.cpp) and the tracer's checks (case_validate_tracer.cpp). Internal to
// lbdem_case.

#include <fmt/format.h>

#include <string>

#include "case_config.h"

namespace lbdem::coupling::detail {

inline std::string sideKey(lbm::Side s, const char* key) {
  return fmt::format("boundary.{}.{}", lbm::sideName(s), key);
}

// back and front are the faces normal to z: a 3D case's only.
void refuseZSideIn2D(const CaseConfig& c, const char* key, lbm::Side side);

// An inlet (or its outlet) on a face normal to x or y of a 3D case inside the column's wall
// (domain.cylinder_diameter, a cylinder along z) lies in the solid outside the cylinder: the
// face meets the fluid nowhere, or along a line where the cylinder spans the box. Refused,
// naming `key`.
void refuseSideAcrossCylinder(const CaseConfig& c, const char* key, lbm::Side side);

// The open sides a 3D case inside the column's wall gives itself (a pressure or velocity face
// normal to x or y) lie in the solid outside the cylinder: refused, as an irrigation there is.
void validateSidesAcrossCylinder(const CaseConfig& c);

// The inlet of a solute ([tracer] or [leach], named by `section`): `side`, else the
// irrigation's; an open side that meets the fluid, across an axis that is not periodic, with an
// open side opposite (the outlet). InputError naming <section>.side otherwise.
lbm::Side soluteInlet(const CaseConfig& c, const char* section, std::optional<lbm::Side> side);

// A solute diffusivity whose grid Peclet number at the irrigation's superficial speed (a lower
// bound of the largest pore speed) exceeds maxGridPeclet: refused, naming <section>.<key>.
void refuseUnresolvedDiffusivity(const CaseConfig& c, const char* section, double diffusivity,
                                 double maxGridPeclet, lbm::Side inlet,
                                 const char* key = "diffusivity");

// The bed's checks (case_validate_bed.cpp): [packing], [particles] and [dem] together, a bed of
// voxels, the DEM's whole sub-steps (dem.subSteps derived).
void validateBed(CaseConfig& c);

// The leach's checks (case_validate_leach.cpp): the keys it needs, the mineral given one way,
// its inlet and diffusivities, a shrinking-particle model's DEM.
void validateLeach(CaseConfig& c);

// The tracer's inlet (tracer.side, else the irrigation's) must be an open side; its pulse at
// least one of its time steps.
void validateTracer(CaseConfig& c);

}  // namespace lbdem::coupling::detail
