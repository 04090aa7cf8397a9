# Field output: VTK XML ImageData series (.vti/.pvti/.pvd) and parallel HDF5 snapshots.
add_library(lbdem_io
  field_output.cpp
  vtk_files.cpp
  vtk_series.cpp
  particle_output.cpp
  hdf5_fields.cpp
  checkpoint.cpp
  checked_write.cpp
)
target_include_directories(lbdem_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lbdem_io
  PUBLIC lbdem_lbm
  PRIVATE ${VTK_LIBRARIES} fmt::fmt
)
if(TARGET HDF5::HDF5)
  target_link_libraries(lbdem_io PRIVATE HDF5::HDF5)
else()
  target_include_directories(lbdem_io PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(lbdem_io PRIVATE ${HDF5_C_LIBRARIES})
endif()
vtk_module_autoinit(TARGETS lbdem_io MODULES ${VTK_LIBRARIES})
