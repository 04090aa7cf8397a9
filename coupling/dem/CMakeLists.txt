# The DEM side as the coupling loop sees it (dem_engine.h), its implementations and the one
# place that chooses among them (engine_factory). LIGGGHTS' headers stay private to
# liggghts_engine.cpp.
add_library(lbdem_dem
  deck_text.cpp
  dem_time_step.cpp
  engine_factory.cpp
  liggghts_deck.cpp
  liggghts_engine.cpp
  particle_exchange.cpp
  prescribed_engine.cpp
)
target_include_directories(lbdem_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lbdem_dem
  PUBLIC lbdem_case lbdem_options MPI::MPI_CXX
  PRIVATE fmt::fmt LIGGGHTS::LIGGGHTS)
