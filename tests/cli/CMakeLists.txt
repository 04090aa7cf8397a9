# The lbdem executable end to end: exit statuses and messages, the example cases, --print.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(CASES ${PROJECT_SOURCE_DIR}/cases)
set(SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
file(MAKE_DIRECTORY ${SCRATCH})

function(lbdem_cli_test name status pattern)
  add_test(NAME cli.${name} COMMAND ${EXPECT} ${status} ${pattern} ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
endfunction()

lbdem_cli_test(check_poiseuille 0 "dt = 0.001 s, tau = 0.8" $<TARGET_FILE:lbdem> check ${CASES}/poiseuille.toml)
lbdem_cli_test(check_cavity 0 "tau = 0.8, nu" $<TARGET_FILE:lbdem> check ${CASES}/cavity.toml)
lbdem_cli_test(check_print 0 "magic = 0.1875" $<TARGET_FILE:lbdem> check ${CASES}/cavity.toml --print)
lbdem_cli_test(missing_case 2 "nope.toml: cannot open" $<TARGET_FILE:lbdem> check ${SCRATCH}/nope.toml)
lbdem_cli_test(bad_key 2 "fluid.tua: unknown key. did you mean .fluid.tau." $<TARGET_FILE:lbdem> check ${CASES}/cavity.toml --set fluid.tua=0.7)
lbdem_cli_test(bad_tau 2 "fluid.tau = 0.4 must be greater than 0.5" $<TARGET_FILE:lbdem> check ${CASES}/poiseuille.toml --set fluid.tau=0.4)
lbdem_cli_test(table1_conflict 2 "conflict" $<TARGET_FILE:lbdem> check ${CASES}/poiseuille.toml --set fluid.dt=1e-4)
lbdem_cli_test(bad_command_line 2 "case is required" $<TARGET_FILE:lbdem> run)
lbdem_cli_test(run_cavity 0 "done: .* steps" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity --overwrite --set run.end_time=2.0 output.interval=1.0)
set_tests_properties(cli.run_cavity PROPERTIES FIXTURES_SETUP cavity_run)
lbdem_cli_test(refuses_earlier_run 2 "holds an earlier run" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity --set run.end_time=2.0)
set_tests_properties(cli.refuses_earlier_run PROPERTIES FIXTURES_REQUIRED cavity_run)
add_test(NAME cli.run_cavity_mpi2
         COMMAND ${EXPECT} 0 "2 rank\\(s\\)" ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity_mpi2 --overwrite
                 --set run.end_time=2.0 output.interval=1.0)
set_tests_properties(cli.run_cavity_mpi2 PROPERTIES LABELS "cli;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2)
