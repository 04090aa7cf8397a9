// The tracer's checks of validate() (case_validate_detail.h): its inlet side (taken from the
// irrigation when not given) an open side that meets the fluid, its grid Peclet number at the
// irrigation's speed, its duration two tracer steps at least, its pulse one step at least.

#include <fmt/format.h>

#include <string>

#include "case_config.h"
#include "case_validate_detail.h"

namespace lbdem::coupling::detail {

using lbm::BoundaryType;

// The tracer's inlet (tracer.side, else the irrigation's) must be an open side; its pulse at
// least one of its time steps.
void validateTracer(CaseConfig& c) {
  if (!c.tracer.enabled) return;
  const std::string& file = c.sourceFile;
  if (!c.tracer.side) {
    if (!c.irrigation.rate) {
      throw InputError(file, "tracer.side",
                       "not given, and the case has no irrigation to take it from: name the "
                       "inlet side (left, right, bottom or top; back or front in 3D)");
    }
    c.tracer.side = c.irrigation.side;
  }
  refuseZSideIn2D(c, "tracer.side", *c.tracer.side);
  const int inlet = int(*c.tracer.side);
  if (c.sides[inlet].type == lbm::BoundaryType::Periodic ||
      c.sides[inlet ^ 1].type == lbm::BoundaryType::Periodic) {
    throw InputError(file, "tracer.side",
                     fmt::format("'{}': that axis is periodic; a tracer test needs an inlet and "
                                 "an outlet",
                                 choiceName(*c.tracer.side)));
  }
  // The solute enters where the water does: through an open side (pressure or velocity; the
  // irrigation's are set above) that meets the fluid, and leaves through the opposite one.
  refuseSideAcrossCylinder(c, "tracer.side", *c.tracer.side);
  for (const int s : {inlet, inlet ^ 1}) {
    if (c.sides[s].type != BoundaryType::Wall) continue;
    throw InputError(
        file, "tracer.side",
        fmt::format("\"{}\": the {} side{} is a wall (boundary.{}.type); the tracer's inlet "
                    "and its outlet, the opposite side, must be open sides (pressure or velocity) "
                    "that the flow crosses",
                    choiceName(*c.tracer.side), lbm::sideName(lbm::Side(s)),
                    s == inlet ? "" : ", its outlet,", lbm::sideName(lbm::Side(s))));
  }
  // An irrigated case's superficial speed U is a lower bound of its largest pore speed (the
  // pores' mean is U / porosity): a grid Peclet number above the limit at U is refused now,
  // before the flow runs, rather than once it has.
  const double lowest = c.irrigation.velocity * c.domain.dx / c.tracer.diffusivity;
  if (c.irrigation.rate && inlet == int(c.irrigation.side) && lowest > c.tracer.maxGridPeclet) {
    throw InputError(
        file, "tracer.diffusivity",
        fmt::format(
            "{} m^2/s is not resolved by this lattice: its grid Peclet number is at least "
            "{:.3g} (the superficial speed {:.3g} m/s x dx / D; the pores run faster), "
            "above tracer.max_grid_peclet = {:g}; at this dx it needs at least {:.3g} m^2/s "
            "(the run finds the exact limit from the pore speeds), or refine domain.dx "
            "below {:.3g} m",
            c.tracer.diffusivity, lowest, c.irrigation.velocity, c.tracer.maxGridPeclet,
            c.irrigation.velocity * c.domain.dx / c.tracer.maxGridPeclet,
            c.domain.dx * c.tracer.maxGridPeclet / lowest));
  }
  const double dt = c.tracer.timeStep.value_or(0.0);  // the default is set by the flow
  // The breakthrough curve needs two samples: two tracer steps (llround(duration / step) of them
  // run). The default step is chosen after the flow, 0.1 node at the fastest pore speed; that
  // speed is at most max_grid_peclet D / dx (else the test is refused), so the step is at least
  // 0.1 dx^2 / (max_grid_peclet D).
  if (const auto& duration = c.tracer.duration) {
    const double step = dt > 0.0 ? dt
                                 : 0.1 * c.domain.dx * c.domain.dx /
                                       (c.tracer.maxGridPeclet * c.tracer.diffusivity);
    if (!(*duration / step >= 1.5)) {  // llround(duration / step) < 2
      throw InputError(
          file, "tracer.duration",
          dt > 0.0
              ? fmt::format("{} s is under two tracer steps of tracer.time_step = {} s (the "
                            "breakthrough curve needs two samples): use at least {:.6g} s",
                            *duration, dt, 2.0 * dt)
              : fmt::format("{} s is under two tracer steps (the breakthrough curve needs two "
                            "samples), and the step chosen after the flow (the fastest pore speed "
                            "crossing 0.1 node) is at least {:.6g} s here, where the grid Peclet "
                            "number reaches tracer.max_grid_peclet = {:g}: use at least {:.6g} s "
                            "(more where the flow is slower), or give tracer.time_step",
                            *duration, step, c.tracer.maxGridPeclet, 2.0 * step));
    }
  }
  if (c.tracer.injection == TracerInjection::Pulse && c.tracer.pulseDuration < dt) {
    throw InputError(file, "tracer.pulse_duration",
                     fmt::format("{} s is shorter than the tracer's time step, {} s",
                                 c.tracer.pulseDuration, dt));
  }
}

}  // namespace lbdem::coupling::detail
