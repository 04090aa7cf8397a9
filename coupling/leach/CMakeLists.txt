# The leach's particle models (shrinking_core): how fast the mineral of one particle dissolves
# (shrinking core, shrinking particle; sphere and cylinder), SI; and where the particles meet the
# solute lattice (particle_surfaces): their covered nodes, surfaces and reagent sinks; the
# quasi-steady leach of a fixed bed, split over the flow's ranks (quasi_steady_leach), on the
# flow's velocity made to conserve volume on the solute's nodes (conserving_carrier); the
# particles' grades drawn about the case's (grade_spread).
add_library(lbdem_leach
  shrinking_core.cpp
  grade_spread.cpp
  particle_surfaces.cpp
  conserving_carrier.cpp
  quasi_steady_leach.cpp
)
target_include_directories(lbdem_leach PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lbdem_leach PUBLIC lbdem_lbm lbdem_options)
