# Test suite. Labels: unit (fast checks of one type), verification (analytic solutions and
# convergence orders), mpi (several ranks), cli (the lbdem executable end to end).
find_package(GTest REQUIRED)

add_library(lbdem_test_main STATIC mpi_main.cpp)
target_link_libraries(lbdem_test_main PUBLIC GTest::gtest MPI::MPI_CXX lbdem_options)
target_include_directories(lbdem_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# One OpenMP thread per test process: ctest runs tests side by side (tests of threading set
# their own count).
set(LBDEM_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMP_NUM_THREADS=1")

# lbdem_add_test(NAME SOURCES... LIBS ... LABELS ... [RANKS n ...])
# Registers the test once per rank count (serial when RANKS is not given).
function(lbdem_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS;RANKS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE lbdem_test_main ${T_LIBS})
  if(NOT T_RANKS)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "${LBDEM_MPI_ENV}")
  else()
    foreach(n ${T_RANKS})
      add_test(NAME ${name}_np${n}
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} --oversubscribe
                       ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${name}> ${MPIEXEC_POSTFLAGS})
      set_tests_properties(${name}_np${n} PROPERTIES LABELS "${T_LABELS};mpi"
                           ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS ${n})
    endforeach()
  endif()
endfunction()

add_subdirectory(lbm)
add_subdirectory(coupling)
add_subdirectory(cli)
add_subdirectory(io)
add_subdirectory(postprocess)
add_subdirectory(fuzz)
