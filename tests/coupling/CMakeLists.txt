# The driver's tests, in folders that mirror coupling/: case/, leach/, dem/, bed/, run/ (data/
# holds the inputs they share).
lbdem_add_test(test_case_config SOURCES case/test_case_config.cpp LIBS lbdem_coupling LABELS unit)
# The shrinking core and shrinking particle against Levenspiel's closed forms and an RK4 leach.
lbdem_add_test(test_shrinking_core SOURCES leach/test_shrinking_core.cpp LIBS lbdem_leach LABELS unit)
# The particles' grades about the case's: the truncated lognormal, and the law in proportion.
lbdem_add_test(test_grade_spread SOURCES leach/test_grade_spread.cpp LIBS lbdem_leach LABELS unit)
# A sphere's and a disk's uptake through a resolved film against the concentric closed forms;
# the surface sinks' balance and sharing, split over blocks.
lbdem_add_test(test_particle_surfaces SOURCES leach/test_particle_surfaces.cpp LIBS lbdem_leach
               LABELS verification)
# The quasi-steady leach of a fixed bed: its balances, its step's error, the closed form.
lbdem_add_test(test_quasi_steady_leach SOURCES leach/test_quasi_steady_leach.cpp LIBS lbdem_leach
               LABELS verification)
# The leach's carrier: a uniform feed stays uniform past disks and a sphere on it.
lbdem_add_test(test_conserving_carrier SOURCES leach/test_conserving_carrier.cpp LIBS lbdem_leach
               LABELS verification)
# A regular bed at low conversion against a one-dimensional advection-dispersion-reaction model.
lbdem_add_test(test_leach_adr_1d SOURCES leach/test_leach_adr_1d.cpp LIBS lbdem_leach
               LABELS verification)
# The same leach split over 2 and 4 ranks against one block: the same curve to round-off.
lbdem_add_test(test_quasi_steady_leach_ranks SOURCES leach/test_quasi_steady_leach_ranks.cpp
               LIBS lbdem_leach LABELS verification RANKS 2 4)
# The DEM step against the Rayleigh time step of the case's particles.
lbdem_add_test(test_dem_time_step SOURCES dem/test_dem_time_step.cpp LIBS lbdem_coupling LABELS unit)
# MLUPS and ETA of a run and of a restarted one.
lbdem_add_test(test_progress SOURCES run/test_progress.cpp LIBS lbdem_coupling LABELS unit)
# The steady-state stop on a prescribed field whose change per window is known.
lbdem_add_test(test_steady_check SOURCES run/test_steady_check.cpp LIBS lbdem_coupling LABELS unit)
lbdem_add_test(test_simulation SOURCES run/test_simulation.cpp
               LIBS lbdem_coupling nlohmann_json::nlohmann_json LABELS verification)
target_compile_definitions(test_simulation PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# LiggghtsEngine (LIGGGHTS as a library) on liggghts_inputs/single_disk.lmp, and in 3D on
# single_sphere.lmp with the 60 mm cylinder pour; 1 and 2 ranks.
set(LIGGGHTS_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/liggghts_scratch)
file(MAKE_DIRECTORY ${LIGGGHTS_SCRATCH})
foreach(engine_test test_liggghts_engine test_liggghts_engine3d)
  lbdem_add_test(${engine_test} SOURCES dem/${engine_test}.cpp LIBS lbdem_coupling LABELS unit
                 RANKS 1 2)
  target_compile_definitions(${engine_test} PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LBDEM_TEST_SCRATCH="${LIGGGHTS_SCRATCH}")
endforeach()
# A user's own deck: the pre-flight check (time step, ignored case keys, integrator, includes,
# variables nobody sets, pour decks, ${run_dir}) and what the engine checks after the deck.
lbdem_add_test(test_liggghts_engine_deck SOURCES dem/test_liggghts_engine_deck.cpp LIBS lbdem_coupling
               LABELS unit)
target_compile_definitions(test_liggghts_engine_deck PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           LBDEM_TEST_SCRATCH="${LIGGGHTS_SCRATCH}")

# What a user sees of a bad deck: liggghts_deck_probe DECK LOG [NAME=VALUE...] starts a
# LiggghtsEngine on it. LIGGGHTS ends the process on a deck error (status 1) and its ERROR line
# must be on the terminal; a deck checkDeck refuses never reaches LIGGGHTS (status 2).
add_executable(liggghts_deck_probe dem/liggghts_deck_probe.cpp)
target_link_libraries(liggghts_deck_probe PRIVATE lbdem_coupling MPI::MPI_CXX)
set(LIGGGHTS_DECKS ${CMAKE_CURRENT_BINARY_DIR}/liggghts_decks)
file(WRITE ${LIGGGHTS_DECKS}/unknown_command.lmp
     "units si\ndimension 2\nfrobnicate 1 2 3\nfix lb all couple/lb/onetoone\nfix i all nve/sphere\n"
     "fix e2d all enforce2d\n")
file(WRITE ${LIGGGHTS_DECKS}/zero_gravity.lmp
     "units si\ndimension 2\natom_style granular\nboundary f f p\n"
     "region box block 0 1 0 1 -0.5 0.5 units box\ncreate_box 1 box\n"
     "fix grav all gravity 0 vector 0 0 0\nfix lb all couple/lb/onetoone\nfix i all nve/sphere\n"
     "fix e2d all enforce2d\n")
file(WRITE ${LIGGGHTS_DECKS}/enforce2d_first.lmp
     "units si\ndimension 2\nfix e2d all enforce2d\nfix lb all couple/lb/onetoone\n")
set(PROBE $<TARGET_FILE:liggghts_deck_probe>)
set(EXPECT ${PROJECT_SOURCE_DIR}/tests/cli/expect.sh)
set(DISK_VARS dt_dem=1e-5 rho_p=2500 xmin=0 xmax=0.1 ymin=0 ymax=0.1 young=1e7 poisson=0.3
              restitution=0.9 friction=0.5 x0=0.05 y0=0.05 d=0.01 gx=0 gy=-9.81)
add_test(NAME liggghts.deck_ok
         COMMAND ${EXPECT} 0 "single_disk.lmp: 1 particles"
                 ${PROBE} ${PROJECT_SOURCE_DIR}/liggghts_inputs/single_disk.lmp
                 ${LIGGGHTS_SCRATCH}/deck_ok.log ${DISK_VARS})
# error->all: MPI_Finalize, exit(1)
add_test(NAME liggghts.deck_error
         COMMAND ${EXPECT} 1 "lbdem: LIGGGHTS error \\(see .*deck_error.log\\): ERROR: Unknown command: frobnicate 1 2 3"
                 ${PROBE} ${LIGGGHTS_DECKS}/unknown_command.lmp ${LIGGGHTS_SCRATCH}/deck_error.log)
add_test(NAME liggghts.deck_error_np2
         COMMAND ${EXPECT} 1 "lbdem: LIGGGHTS error \\(see .*\\): ERROR: Unknown command: frobnicate"
                 ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 ${PROBE} ${LIGGGHTS_DECKS}/unknown_command.lmp ${LIGGGHTS_SCRATCH}/deck_error_np2.log)
# error->one: MPI_Abort(world, 1), buffers lost: the message comes through the line-wise sink
add_test(NAME liggghts.deck_error_one
         COMMAND ${EXPECT} 1 "lbdem: LIGGGHTS error \\(see .*\\): ERROR on proc 0: Gravity direction vector = 0"
                 ${PROBE} ${LIGGGHTS_DECKS}/zero_gravity.lmp ${LIGGGHTS_SCRATCH}/deck_error_one.log)
add_test(NAME liggghts.deck_check
         COMMAND ${EXPECT} 2 "enforce2d_first.lmp:3: fix enforce2d comes before fix couple/lb/onetoone \\(line 4\\)"
                 ${PROBE} ${LIGGGHTS_DECKS}/enforce2d_first.lmp ${LIGGGHTS_SCRATCH}/deck_check.log)
set_tests_properties(liggghts.deck_ok liggghts.deck_error liggghts.deck_error_one liggghts.deck_check
                     PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
set_tests_properties(liggghts.deck_error_np2 PROPERTIES LABELS "cli;mpi"
                     ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2)
lbdem_add_test(test_fixed_bed SOURCES run/test_fixed_bed.cpp LIBS lbdem_coupling nlohmann_json::nlohmann_json
               LABELS verification)
lbdem_add_test(test_fixed_bed_mpi SOURCES run/test_fixed_bed.cpp LIBS lbdem_coupling nlohmann_json::nlohmann_json
               LABELS verification RANKS 2 4)

# lbdem driving LIGGGHTS: settling, shear, ranks.
lbdem_add_test(test_coupled SOURCES run/test_coupled.cpp LIBS lbdem_coupling LABELS verification)
target_compile_definitions(test_coupled PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(n 2 4)
  add_test(NAME test_coupled_np${n}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} --oversubscribe ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:test_coupled> --gtest_filter=*Ranks* ${MPIEXEC_POSTFLAGS})
  set_tests_properties(test_coupled_np${n} PROPERTIES LABELS "verification;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS ${n})
endforeach()

# The same in 3D: spheres on the D3Q19 lattice.
lbdem_add_test(test_coupled3d SOURCES run/test_coupled3d.cpp LIBS lbdem_coupling LABELS verification)
target_compile_definitions(test_coupled3d PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(n 2 4)
  add_test(NAME test_coupled3d_np${n}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} --oversubscribe ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:test_coupled3d> --gtest_filter=*Ranks* ${MPIEXEC_POSTFLAGS})
  set_tests_properties(test_coupled3d_np${n} PROPERTIES LABELS "verification;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS ${n})
endforeach()

lbdem_add_test(test_irrigation SOURCES run/test_irrigation.cpp LIBS lbdem_coupling LABELS verification)
target_compile_definitions(test_irrigation PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Disks from images of known packings (rendered, blurred, noisy, dark, 16 bit), and refusals;
# the default bed (cases/column_packing.csv) at several noise levels.
lbdem_add_test(test_image_packing SOURCES bed/test_image_packing.cpp bed/test_image_checks.cpp LIBS lbdem_coupling lbdem_opencv LABELS unit)
target_compile_definitions(test_image_packing PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Spheres from 3D image stacks of known packings (rendered exactly, blurred, noisy, anisotropic,
# dark) written in each format ITK writes, and refusals.
# A 3D fixed-bed case runs on the spheres of a rendered scan.
lbdem_add_test(test_stack_packing SOURCES bed/test_stack_packing.cpp LIBS lbdem_coupling lbdem_opencv LABELS unit)
lbdem_add_test(test_voxel_bed SOURCES bed/test_voxel_bed.cpp LIBS lbdem_coupling LABELS unit)
target_compile_definitions(test_stack_packing PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

lbdem_add_test(test_packing SOURCES bed/test_packing.cpp LIBS lbdem_coupling nlohmann_json::nlohmann_json LABELS verification)
target_compile_definitions(test_packing PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

lbdem_add_test(test_column SOURCES run/test_column.cpp LIBS lbdem_coupling nlohmann_json::nlohmann_json LABELS verification)
target_compile_definitions(test_column PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lbdem_add_test(test_flow_statistics SOURCES run/test_flow_statistics.cpp LIBS lbdem_coupling LABELS unit)
target_compile_definitions(test_flow_statistics PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The run's fields and flow statistics computed slab by slab against the whole-block values:
# the fields read back from VTK and HDF5 (bitwise), the statistics to rounding; 1 and 2 ranks.
lbdem_add_test(test_run_output SOURCES run/test_run_output.cpp
               LIBS lbdem_coupling fmt::fmt ${VTK_LIBRARIES} LABELS unit RANKS 1 2)
target_compile_definitions(test_run_output PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET HDF5::HDF5)
  target_link_libraries(test_run_output PRIVATE HDF5::HDF5)
else()
  target_include_directories(test_run_output PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(test_run_output PRIVATE ${HDF5_C_LIBRARIES})
endif()
vtk_module_autoinit(TARGETS test_run_output MODULES ${VTK_LIBRARIES})
lbdem_add_test(test_residence_time SOURCES run/test_residence_time.cpp LIBS lbdem_coupling LABELS unit)
lbdem_add_test(test_radial_porosity SOURCES bed/test_radial_porosity.cpp LIBS lbdem_coupling LABELS unit)
lbdem_add_test(test_tracer SOURCES run/test_tracer.cpp LIBS lbdem_coupling LABELS verification)
target_compile_definitions(test_tracer PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The tracer test on 2 and 4 ranks against one (each case run serially on rank 0 first).
lbdem_add_test(test_tracer_mpi SOURCES run/test_tracer_mpi.cpp LIBS lbdem_coupling LABELS verification
               RANKS 2 4)
target_compile_definitions(test_tracer_mpi PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lbdem_add_test(test_thread_governor SOURCES run/test_thread_governor.cpp LIBS lbdem_coupling LABELS unit)
# The memory a process may use: its cgroups' limits (v1, v2, nested) in fake /proc and
# /sys/fs/cgroup trees, and the spacing the memory refusal suggests.
lbdem_add_test(test_memory_limit SOURCES run/test_memory_limit.cpp LIBS lbdem_coupling LABELS unit)
lbdem_add_test(test_coarse_start SOURCES run/test_coarse_start.cpp
  LIBS lbdem_coupling nlohmann_json::nlohmann_json fmt::fmt LABELS verification)
target_compile_definitions(test_coarse_start PRIVATE LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
