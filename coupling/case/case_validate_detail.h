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

// The tracer's inlet (tracer.side, else the irrigation's) must be an open side; its pulse at
// least one of its time steps.
void validateTracer(CaseConfig& c);

}  // namespace lbdem::coupling::detail
