# The case file: TOML read into a typed struct (case_reader), checked as a whole
# (case_validate; an inlet side's, the tracer's and the leach's checks in case_validate_sides,
# case_validate_tracer and case_validate_leach), written back as TOML (case_toml).
add_library(lbdem_case
  case_reader.cpp
  case_toml.cpp
  case_validate.cpp
  case_validate_sides.cpp
  case_validate_tracer.cpp
  case_validate_leach.cpp
  case_validate_bed.cpp
)
target_include_directories(lbdem_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lbdem_case
  PUBLIC lbdem_lbm lbdem_options MPI::MPI_CXX
  PRIVATE lbdem_leach fmt::fmt tomlplusplus::tomlplusplus)
