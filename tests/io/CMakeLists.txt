# Tests of the field output (VTK series and parallel HDF5), on 1 and on 2 ranks; the MPI tests
# use the suite's GoogleTest main (tests/mpi_main.cpp).
add_executable(test_field_output test_field_output.cpp)
target_link_libraries(test_field_output PRIVATE lbdem_io lbdem_test_main ${VTK_LIBRARIES})
if(TARGET HDF5::HDF5)
  target_link_libraries(test_field_output PRIVATE HDF5::HDF5)
else()
  target_include_directories(test_field_output PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(test_field_output PRIVATE ${HDF5_C_LIBRARIES})
endif()
vtk_module_autoinit(TARGETS test_field_output MODULES ${VTK_LIBRARIES})

set(_lbdem_io_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_test(NAME io.field_output COMMAND test_field_output)
add_test(NAME io.field_output_mpi2
  COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe ${MPIEXEC_PREFLAGS}
          $<TARGET_FILE:test_field_output> ${MPIEXEC_POSTFLAGS})
set_tests_properties(io.field_output io.field_output_mpi2 PROPERTIES
  LABELS unit
  ENVIRONMENT "${_lbdem_io_mpi_env}")
set_tests_properties(io.field_output_mpi2 PROPERTIES PROCESSORS 2)

add_executable(test_particle_output test_particle_output.cpp)
target_link_libraries(test_particle_output PRIVATE lbdem_io GTest::gtest ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS test_particle_output MODULES ${VTK_LIBRARIES})
add_test(NAME io.particle_output COMMAND test_particle_output)
set_tests_properties(io.particle_output PROPERTIES LABELS unit ENVIRONMENT "${_lbdem_io_mpi_env}")

# The checked write of every output and the ranks' agreement on a failure, on 1 and 2 ranks.
add_executable(test_checked_write test_checked_write.cpp)
target_link_libraries(test_checked_write PRIVATE lbdem_io lbdem_test_main fmt::fmt)
add_test(NAME io.checked_write COMMAND test_checked_write)
add_test(NAME io.checked_write_mpi2
  COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe ${MPIEXEC_PREFLAGS}
          $<TARGET_FILE:test_checked_write> ${MPIEXEC_POSTFLAGS})
set_tests_properties(io.checked_write io.checked_write_mpi2 PROPERTIES
  LABELS unit
  ENVIRONMENT "${_lbdem_io_mpi_env}")
set_tests_properties(io.checked_write_mpi2 PROPERTIES LABELS "unit;mpi" PROCESSORS 2)

# 3D output and checkpoints (VTK, HDF5 C API and h5py read-back, restart on other rank counts)
# on 1, 2 and 4 ranks.
lbdem_add_test(test_field_output_3d SOURCES test_field_output_3d.cpp
               LIBS lbdem_io ${VTK_LIBRARIES} LABELS unit RANKS 1 2 4)
target_compile_definitions(test_field_output_3d PRIVATE
  LBDEM_IO_H5PY_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/check_fields_3d.py")
if(TARGET HDF5::HDF5)
  target_link_libraries(test_field_output_3d PRIVATE HDF5::HDF5)
else()
  target_include_directories(test_field_output_3d PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(test_field_output_3d PRIVATE ${HDF5_C_LIBRARIES})
endif()
vtk_module_autoinit(TARGETS test_field_output_3d MODULES ${VTK_LIBRARIES})

# Fields written from CellField::fill (a component at a time) against the same fields from
# interleaved data, and checkpoint arrays read a component at a time, on 1 and 2 ranks.
lbdem_add_test(test_field_fill SOURCES test_field_fill.cpp LIBS lbdem_io LABELS unit RANKS 1 2)
if(TARGET HDF5::HDF5)
  target_link_libraries(test_field_fill PRIVATE HDF5::HDF5)
else()
  target_include_directories(test_field_fill PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(test_field_fill PRIVATE ${HDF5_C_LIBRARIES})
endif()
