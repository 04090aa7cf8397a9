# The driver side: the case file, the run loop and the lbdem executable. Later: the DEM engine
# interface and its LIGGGHTS implementation (the only code that includes LIGGGHTS headers).
add_library(lbdem_coupling
  case_config.cpp
  particle_file.cpp
  prescribed_engine.cpp
  simulation.cpp
)
target_include_directories(lbdem_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lbdem_coupling
  PUBLIC lbdem_lbm lbdem_options
  PRIVATE lbdem_io fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

add_executable(lbdem main.cpp)
target_link_libraries(lbdem PRIVATE lbdem_coupling CLI11::CLI11 fmt::fmt)
set_target_properties(lbdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The LIGGGHTS engine: LIGGGHTS' headers stay private to liggghts_engine.cpp.
target_sources(lbdem_coupling PRIVATE liggghts_engine.cpp)
target_link_libraries(lbdem_coupling PRIVATE LIGGGHTS::LIGGGHTS)
