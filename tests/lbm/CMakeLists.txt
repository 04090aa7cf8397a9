lbdem_add_test(test_stencil SOURCES test_stencil.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_band_queue SOURCES test_band_queue.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_units SOURCES test_units.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_channel_flows SOURCES test_channel_flows.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_conservation SOURCES test_conservation.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_decomposition SOURCES test_decomposition.cpp LIBS lbdem_lbm LABELS verification
               RANKS 2 4)
lbdem_add_test(test_disk_overlap SOURCES test_disk_overlap.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_sphere_overlap SOURCES test_sphere_overlap.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_solid_field SOURCES test_solid_field.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_solid_field_mpi SOURCES test_solid_field.cpp LIBS lbdem_lbm LABELS unit RANKS 2)
lbdem_add_test(test_immersed_boundary SOURCES test_immersed_boundary.cpp LIBS lbdem_lbm LABELS verification)
# The 40-nodes-per-diameter Schafer-Turek run (about a minute): `ctest -L long`.
add_test(NAME test_immersed_boundary_long COMMAND test_immersed_boundary --gtest_filter=SchaferTurek.*)
set_tests_properties(test_immersed_boundary_long PROPERTIES LABELS "verification;long"
                     ENVIRONMENT "LBDEM_LONG=1;${LBDEM_MPI_ENV}")
lbdem_add_test(test_stream_collide SOURCES test_stream_collide.cpp LIBS lbdem_lbm LABELS unit)
if(TARGET lbdem_lbm_avx2)
  # The same on the AVX2 path, where the native build takes the AVX-512 one (lbm/CMakeLists.txt).
  # (lbdem_lbm_avx2 carries -mno-avx512f to the tests' own sources, after -march=native.)
  lbdem_add_test(test_stream_collide_avx2 SOURCES test_stream_collide.cpp LIBS lbdem_lbm_avx2
                 LABELS unit)
  lbdem_add_test(test_cell_boundary_avx2 SOURCES test_cell_boundary.cpp LIBS lbdem_lbm_avx2
                 LABELS unit)
endif()
lbdem_add_test(test_lattice3d SOURCES test_lattice3d.cpp LIBS lbdem_lbm LABELS verification
               RANKS 1 2 4)
lbdem_add_test(test_duct_flows SOURCES test_duct_flows.cpp LIBS lbdem_lbm LABELS verification)
# The 64-nodes-across duct (a few minutes): `ctest -L long`.
add_test(NAME test_duct_flows_long COMMAND test_duct_flows --gtest_filter=*Long*)
set_tests_properties(test_duct_flows_long PROPERTIES LABELS "verification;long"
                     ENVIRONMENT "LBDEM_LONG=1;${LBDEM_MPI_ENV}")
lbdem_add_test(test_spheres SOURCES test_spheres.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_clumps SOURCES test_clumps.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_cylinder_wall SOURCES test_cylinder_wall.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_cell_boundary SOURCES test_cell_boundary.cpp LIBS lbdem_lbm LABELS unit)
# The tau study of the immersed boundary (a few minutes single-threaded): `ctest -L long`.
lbdem_add_test(test_tau_dependence SOURCES test_tau_dependence.cpp LIBS lbdem_lbm LABELS verification long)
# The solute lattice against analytic results, its balance and exactness, and its reactions
# (sinks and sources); on the AVX2 path too (two vectors per line).
foreach(name test_advection_diffusion test_solute_balance test_solute_reactions)
  lbdem_add_test(${name} SOURCES ${name}.cpp LIBS lbdem_lbm LABELS verification)
  if(TARGET lbdem_lbm_avx2)
    lbdem_add_test(${name}_avx2 SOURCES ${name}.cpp LIBS lbdem_lbm_avx2 LABELS verification)
  endif()
endforeach()
# The solute's line update against the node-by-node reference, on the AVX2 path too.
lbdem_add_test(test_solute_reference SOURCES test_solute_reference.cpp LIBS lbdem_lbm
               LABELS verification)
if(TARGET lbdem_lbm_avx2)
  lbdem_add_test(test_solute_reference_avx2 SOURCES test_solute_reference.cpp
                 LIBS lbdem_lbm_avx2 LABELS verification)
endif()
# Single-precision populations against double (issue 37): convergence, drag, conservation,
# restarts; on the AVX2 path too; and the 2-rank state against the 1-rank one, bitwise.
foreach(name test_single_precision test_single_precision_rounding)
  lbdem_add_test(${name} SOURCES ${name}.cpp LIBS lbdem_lbm LABELS verification)
  if(TARGET lbdem_lbm_avx2)
    lbdem_add_test(${name}_avx2 SOURCES ${name}.cpp LIBS lbdem_lbm_avx2 LABELS verification)
  endif()
endforeach()
add_test(NAME test_single_precision_rounding_np2
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe ${MPIEXEC_PREFLAGS}
                 $<TARGET_FILE:test_single_precision_rounding> ${MPIEXEC_POSTFLAGS}
                 --gtest_filter=SinglePrecisionRanks.*)
set_tests_properties(test_single_precision_rounding_np2 PROPERTIES LABELS "verification;mpi"
                     ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2)
