# The lbdem executable: run and check (main.cpp), sweep (batches of runs), bench, image-packing.
add_library(lbdem_app
  bench.cpp
  bench_bandwidth.cpp
  bench_solute.cpp
  sweep.cpp
  sweep_local.cpp
  sweep_slurm.cpp
  sweep_table.cpp
)
target_include_directories(lbdem_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# `lbdem bench` finds the default column's packing and coupled case in the source tree.
set_source_files_properties(bench.cpp PROPERTIES COMPILE_DEFINITIONS LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(lbdem_app
  PUBLIC lbdem_coupling
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json)

add_executable(lbdem main.cpp)
target_link_libraries(lbdem PRIVATE lbdem_app CLI11::CLI11 fmt::fmt)
set_target_properties(lbdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
