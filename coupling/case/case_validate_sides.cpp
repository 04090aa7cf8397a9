// The checks of where a 3D case's flow may enter: a face normal to z only in 3D, and inside the
// column's wall (domain.cylinder_diameter) no inlet, outlet or open side on a face normal to x
// or y (case_validate_detail.h). validate() (case_validate.cpp) and the tracer's checks call them.

#include <fmt/format.h>

#include <string>

#include "case_config.h"
#include "case_validate_detail.h"

namespace lbdem::coupling::detail {

using lbm::BoundaryType;

// back and front are the faces normal to z: a 3D case's only.
void refuseZSideIn2D(const CaseConfig& c, const char* key, lbm::Side side) {
  if (c.domain.threeD() || int(side) < 4) return;
  throw InputError(c.sourceFile, key,
                   fmt::format("\"{}\" is a face normal to z, which a 2D case does not have: "
                               "use left, right, bottom or top",
                               choiceName(side)));
}

// An inlet (or its outlet) on a face normal to x or y of a 3D case inside the column's wall
// (domain.cylinder_diameter, a cylinder along z) lies in the solid outside the cylinder: the
// face meets the fluid nowhere, or along a line where the cylinder spans the box. Refused,
// naming `key`.
void refuseSideAcrossCylinder(const CaseConfig& c, const char* key, lbm::Side side) {
  if (!c.domain.threeD() || !c.domain.cylinderDiameter || int(side) >= 4) return;
  const double across = int(side) < 2 ? c.domain.width : c.domain.height;
  const double solid = 0.5 * (across - *c.domain.cylinderDiameter);  // wall to cylinder
  throw InputError(
      c.sourceFile, key,
      fmt::format("\"{}\": the face normal to {} lies outside the column's wall "
                  "(domain.cylinder_diameter = {} m runs along z, {}); an inlet must meet the "
                  "fluid: use back or front, the column's ends",
                  choiceName(side), int(side) < 2 ? "x" : "y", *c.domain.cylinderDiameter,
                  solid >= c.domain.dx * (1.0 - 1e-9)
                      ? fmt::format("{:.4g} m of solid between it and the face", solid)
                      : std::string("touching the face along a line only")));
}

// The open sides a 3D case inside the column's wall gives itself (a pressure or velocity face
// normal to x or y) lie in the solid outside the cylinder: refused, as an irrigation there is.
void validateSidesAcrossCylinder(const CaseConfig& c) {
  if (!c.domain.threeD() || !c.domain.cylinderDiameter) return;
  for (int index = 0; index < 4; ++index) {
    const BoundaryType t = c.sides[std::size_t(index)].type;
    if (t != BoundaryType::Pressure && t != BoundaryType::Velocity) continue;
    const lbm::Side s = lbm::Side(index);
    throw InputError(
        c.sourceFile, sideKey(s, "type"),
        fmt::format("\"{}\": the {} face is normal to {} and lies outside the column's wall "
                    "(domain.cylinder_diameter = {} m runs along z): an open side must meet the "
                    "fluid; inside the cylinder the flow enters and leaves through back and front",
                    t == BoundaryType::Pressure ? "pressure" : "velocity", lbm::sideName(s),
                    index < 2 ? "x" : "y", *c.domain.cylinderDiameter));
  }
}

}  // namespace lbdem::coupling::detail
