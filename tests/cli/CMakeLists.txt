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
# Grid sequencing (run.coarse_levels) where the case cannot have it, and a 3D image packing.
lbdem_cli_test(coarse_levels_too_many 2 "run.coarse_levels: 4: no coarse start here: domain.width is 200 nodes, not a multiple of 16 .set it to 0." $<TARGET_FILE:lbdem> check ${CASES}/column.toml --set run.coarse_levels=4)
lbdem_cli_test(coarse_levels_moving_bed 2 "run.coarse_levels: 1: no coarse start here: the particles move with the DEM" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set run.steady_tolerance=1e-6 run.coarse_levels=1)
lbdem_cli_test(coarse_levels_range 2 "run.coarse_levels: 5: expected 0 .start from rest. to 4 coarser lattices" $<TARGET_FILE:lbdem> check ${CASES}/column.toml --set run.coarse_levels=5)
lbdem_cli_test(check_names_coarse_lattices 0 "start: from the steady flow of the same case on 100 x 300 nodes, itself started from 50 x 150 .run.coarse_levels = 2" $<TARGET_FILE:lbdem> check ${CASES}/column.toml)
lbdem_cli_test(image_packing_3d_hough 2 "packing.method: .hough. finds circles in a 2D section" $<TARGET_FILE:lbdem> check ${CASES}/column3d.toml --set packing.source=image packing.image=${CASES} packing.method=hough)
lbdem_cli_test(image_packing_2d_folder 2 "packing.image: .*: a directory, not an image .a stack of slices is for a 3D case" $<TARGET_FILE:lbdem> check ${CASES}/column.toml --set packing.source=image packing.image=${CASES} packing.pixel_size=1e-4)
# A 3D pour grown towards a porosity its spheres cannot pack to, relaxed by the DEM: refused when
# the DEM pushes spheres out of the domain, naming relax_time = 0 (growth at the centres).
# The pour's wall follows the lattice's cylinder (lbdem sets cyl_r, cyl_cx, cyl_cy from
# domain.cylinder_diameter): a narrower box moves the axis, and no poured sphere is cut by the wall
# (the run refuses one with exit 2).
lbdem_cli_test(pour_follows_the_cylinder 0 "^done: 2 steps" $<TARGET_FILE:lbdem> run ${CASES}/column3d.toml --out ${SCRATCH}/pour_follows --overwrite --quiet --set domain.dx=1.2e-3 domain.width=0.0612 domain.height=0.0612 run.coarse_levels=0 run.max_steps=2)
lbdem_cli_test(target_porosity_3d_pushed_out 2 "packing.target_porosity: 0.35: growing the radii by .* the DEM pushed .* of the 420 particles out of the domain. set packing.relax_time = 0" $<TARGET_FILE:lbdem> run ${CASES}/column3d.toml --out ${SCRATCH}/pushed_out --overwrite --set packing.target_porosity=0.35 run.end_time=0.006 run.coarse_levels=0)
lbdem_cli_test(table1_conflict 2 "conflict" $<TARGET_FILE:lbdem> check ${CASES}/poiseuille.toml --set fluid.dt=1e-4)
lbdem_cli_test(bad_command_line 2 "case is required" $<TARGET_FILE:lbdem> run)
lbdem_cli_test(run_cavity 0 "done: .* steps" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity --overwrite --set run.end_time=2.0 output.interval=1.0)
set_tests_properties(cli.run_cavity PROPERTIES FIXTURES_SETUP cavity_run)
# --quiet leaves out the start and the progress lines, not the result: the done line and the
# checkpoint's path stay.
lbdem_cli_test(quiet_keeps_the_result 0 "^done: .* steps.*\ncheckpoint: .*cavity_quiet/checkpoint_[0-9]+$" bash -c "out=$($<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity_quiet --overwrite --quiet --set run.end_time=0.5 run.progress_interval=1e-6 output.vtk=false output.hdf5=false) && ! printf '%s\\n' \"$out\" | grep -Eq '^(running up to|step )' && printf '%s\\n' \"$out\"")
lbdem_cli_test(refuses_earlier_run 2 "holds an earlier run" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity --set run.end_time=2.0)
set_tests_properties(cli.refuses_earlier_run PROPERTIES FIXTURES_REQUIRED cavity_run)
add_test(NAME cli.run_cavity_mpi2
         COMMAND ${EXPECT} 0 "2 rank\\(s\\)" ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                 $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity_mpi2 --overwrite
                 --set run.end_time=2.0 output.interval=1.0)
set_tests_properties(cli.run_cavity_mpi2 PROPERTIES LABELS "cli;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2)

# Particle beds.
set(BAD ${CMAKE_CURRENT_BINARY_DIR}/bad_particles)
file(MAKE_DIRECTORY ${BAD})
file(WRITE ${BAD}/missing_column.csv "id,x,y\n1,0.01,0.01\n")
file(WRITE ${BAD}/not_a_number.csv "id,x,y,r\n1,0.01,abc,0.002\n")
file(WRITE ${BAD}/outside.csv "id,x,y,r\n1,0.01,0.05,0.002\n")
file(WRITE ${BAD}/on_wall.csv "id,x,y,r\n1,0.0005,0.02,0.002\n")
file(WRITE ${BAD}/tiny.csv "id,x,y,r\n1,0.01,0.02,0.0001\n")
file(WRITE ${BAD}/duplicate.csv "id,x,y,r\n1,0.01,0.02,0.002\n1,0.01,0.03,0.002\n")
lbdem_cli_test(check_fixed_bed 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml)
lbdem_cli_test(particles_missing_file 2 "nope.csv: cannot open the particle file" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/nope.csv)
lbdem_cli_test(particles_missing_column 2 "missing_column.csv: line 1: .* \"r\" is missing" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/missing_column.csv)
lbdem_cli_test(particles_not_a_number 2 "not_a_number.csv: line 2: y = \"abc\" is not a finite number" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/not_a_number.csv)
lbdem_cli_test(particles_outside 2 "outside.csv: particle 1: centre .* lies outside the domain" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/outside.csv)
lbdem_cli_test(particles_on_wall 2 "on_wall.csv: particle 1: .* overlaps a wall" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/on_wall.csv)
lbdem_cli_test(particles_tiny 2 "tiny.csv: particle 1: .* under 2 lattice cells" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/tiny.csv)
lbdem_cli_test(particles_duplicate 2 "duplicate.csv: line 3: id 1 appears twice" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.file=${BAD}/duplicate.csv)
lbdem_cli_test(bad_operator 2 "particles.solid_operator: .nt. is not one of" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed.toml --set particles.solid_operator=nt)
lbdem_cli_test(run_fixed_bed 0 "done: .* steady" $<TARGET_FILE:lbdem> run ${CASES}/fixed_bed.toml --out ${SCRATCH}/fixed_bed --overwrite)

# LIGGGHTS decks and sub-cycling.
file(WRITE ${BAD}/no_coupling.lmp "units si\ndimension 2\natom_style granular\nfix two_d all enforce2d\n")
file(WRITE ${BAD}/broken.lmp "units si\ndimension 2\natom_style granular\nboundary f f p\nregion domain block 0 0.02 0 0.06 -0.5 0.5 units box\ncreate_box 1 domain\ntimestep \${dt_dem}\nfix lb all couple/lb/onetoone\nfix integrate all nve/sphere\nfix two_d all enforce2d\nfrobnicate 1 2 3\n")
lbdem_cli_test(check_settling_disk 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml)
lbdem_cli_test(dem_substeps 2 "dem.dt: the lattice time step 4e-05 s is 1.33333 DEM time steps of 3e-05 s. it must be a whole number" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.dt=3e-5)
lbdem_cli_test(dem_missing_deck 2 "dem.deck: .*nope.lmp" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${BAD}/nope.lmp)
lbdem_cli_test(dem_no_coupling_fix 2 "no_coupling.lmp.*couple/lb/onetoone" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${BAD}/no_coupling.lmp)
lbdem_cli_test(dem_deck_error 1 "LIGGGHTS error .*Unknown command: frobnicate" $<TARGET_FILE:lbdem> run ${CASES}/settling_disk.toml --out ${SCRATCH}/broken_deck --overwrite --set dem.deck=${BAD}/broken.lmp)
lbdem_cli_test(dem_motion_conflict 2 "particles.motion: with a .dem. deck" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set particles.motion=prescribed)
lbdem_cli_test(run_settling_disk 0 "per lattice step: LBM .* DEM" $<TARGET_FILE:lbdem> run ${CASES}/settling_disk.toml --out ${SCRATCH}/settling --overwrite --set run.end_time=0.05)

# Sweeps: two small cases of the fixed bed, each in its folder, and the table.
file(WRITE ${SCRATCH}/small_sweep.toml "base = \"${CASES}/fixed_bed.toml\"\n[[case]]\nname = \"Q0.3\"\nset = [\"irrigation.rate = 0.3\", \"output.vtk = false\"]\n[[case]]\nname = \"Q0.5\"\nset = [\"irrigation.rate = 0.5\", \"output.vtk = false\"]\n")
file(WRITE ${SCRATCH}/bad_sweep.toml "base = \"${CASES}/fixed_bed.toml\"\n[[case]]\nname = \"typo\"\nset = [\"irrigation.rat = 0.3\"]\n")
lbdem_cli_test(sweep_two_cases 0 "sweep: 2 cases, 0 failed" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --out ${SCRATCH}/sweep --overwrite --jobs 2)
set_tests_properties(cli.sweep_two_cases PROPERTIES FIXTURES_SETUP sweep_run PROCESSORS 2)
lbdem_cli_test(sweep_table 0 "^Q0.5,0,0.5,.*,true," bash -c "grep -q '^Q0.3,0,0.3,.*,true,' ${SCRATCH}/sweep/sweep.csv && test -f ${SCRATCH}/sweep/Q0.3/summary.json && test -f ${SCRATCH}/sweep/Q0.5/summary.json && grep -v '^#' ${SCRATCH}/sweep/sweep.csv")
set_tests_properties(cli.sweep_table PROPERTIES FIXTURES_REQUIRED sweep_run)
lbdem_cli_test(sweep_bad_case 2 "irrigation.rat: unknown key. did you mean .irrigation.rate." $<TARGET_FILE:lbdem> sweep ${SCRATCH}/bad_sweep.toml --out ${SCRATCH}/bad_sweep)
# What a mistyped command line is told: the command, the sweep's own name and --jobs range, a
# sweep whose base is itself, the start line of a run without the steady-state stop.
file(WRITE ${SCRATCH}/self_sweep.toml "base = \"self_sweep.toml\"\n[[case]]\nname = \"a\"\nset = []\n")
lbdem_cli_test(unknown_command 2 "\"frobnicate\" is not a command. the commands are run, check, sweep, bench, image-packing" $<TARGET_FILE:lbdem> frobnicate)
lbdem_cli_test(sweep_help 0 "Usage: lbdem sweep" $<TARGET_FILE:lbdem> sweep --help)
lbdem_cli_test(sweep_jobs_zero 2 "--jobs 0: expected a whole number of cases from 1 to 64" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --jobs 0)
lbdem_cli_test(sweep_base_self 2 "self_sweep.toml: base: .self_sweep.toml. is this sweep file itself" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/self_sweep.toml --out ${SCRATCH}/self_sweep)

# Sweeps on a cluster: --emit slurm writes the paper's five cases as a Slurm job array (nothing
# runs); --tabulate writes sweep.csv from the case folders afterwards.
# lbdem_cli_one_line(NAME STATUS PATTERN COMMAND...): COMMAND exits with STATUS and says
# exactly one line, which matches PATTERN.
function(lbdem_cli_one_line name status pattern)
  add_test(NAME cli.${name}
           COMMAND ${EXPECT} ${status} ${pattern} bash -c "out=$(\"$@\" 2>&1); rc=$?; printf '%s\\n' \"$out\"; if [ \"$(printf '%s\\n' \"$out\" | wc -l)\" -ne 1 ]; then echo 'not one line'; exit 1; fi; exit $rc" one_line ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
endfunction()
set(EMIT ${SCRATCH}/sweep_slurm)
set(EMITTED ${EMIT}/sweep.slurm)
lbdem_cli_test(sweep_emit_slurm 0 "submit with: sbatch .*/sweep_slurm/sweep.slurm" bash -c "rm -rf ${EMIT} && $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --out ${EMIT} --ranks 2 --threads 3 --time 02:30:00 --partition short --account proj42")
set_tests_properties(cli.sweep_emit_slurm PROPERTIES FIXTURES_SETUP sweep_slurm)
# One array task per case, the resources as asked, Slurm's output in the logs folder.
lbdem_cli_test(sweep_slurm_array 0 "^#SBATCH --array=0-4$" bash -c "test $(grep -c '^#SBATCH --array=' ${EMITTED}) -eq 1 && grep -qx '#SBATCH --ntasks=2' ${EMITTED} && grep -qx '#SBATCH --cpus-per-task=3' ${EMITTED} && grep -qx '#SBATCH --time=02:30:00' ${EMITTED} && grep -qx '#SBATCH --partition=short' ${EMITTED} && grep -qx '#SBATCH --account=proj42' ${EMITTED} && grep -qx '#SBATCH --output=${EMIT}/logs/task_%a_job_%A.out' ${EMITTED} && test -d ${EMIT}/logs && grep '^#SBATCH' ${EMITTED}")
# The 3D column's sweep (issue 18): one array task per case of the five.
set(EMIT3D ${SCRATCH}/sweep_slurm_3d)
lbdem_cli_test(sweep_emit_slurm_3d 0 "^5 cases, tasks 0-4, 5 case folders$" bash -c "rm -rf ${EMIT3D} && $<TARGET_FILE:lbdem> sweep ${CASES}/column3d_sweep.toml --emit slurm --out ${EMIT3D} > /dev/null && echo \"$(grep -c ^[0-4]. ${EMIT3D}/cases.txt) cases, tasks $(sed -n 's/^#SBATCH --array=//p' ${EMIT3D}/sweep.slurm), $(ls ${EMIT3D}/*/command.sh | wc -l) case folders\"")
# Every case in the script's list and in cases.txt, in the sweep file's order, each with its folder.
lbdem_cli_test(sweep_slurm_cases 0 "^cases=\\(Q0.3_n35 Q0.4_n35 Q0.5_n35 Q0.5_n30 Q0.5_n25\\)$" bash -c "test $(grep -c '^  [0-9]) command=(' ${EMITTED}) -eq 5 && test -d ${EMIT}/Q0.5_n25 && grep -qx '4	Q0.5_n25	${EMIT}/Q0.5_n25' ${EMIT}/cases.txt && test $(grep -c '^[0-9]	' ${EMIT}/cases.txt) -eq 5 && grep -q '^# submit: *sbatch ${EMITTED}$' ${EMIT}/cases.txt && grep -q '^# tabulate: .* --tabulate' ${EMIT}/cases.txt && grep '^cases=' ${EMITTED}")
# The run command: this lbdem by its absolute path, run, the base case by its absolute path, the
# case's folder and its overrides as the local sweep passes them, under srun with the threads.
lbdem_cli_test(sweep_slurm_command 0 "^  3\\) command=\\(/.*/lbdem run /.*/cases/column.toml --out /.*/Q0.5_n30 --set 'irrigation.rate = 0.5' 'packing.target_porosity = 0.30'\\) ..$" bash -c "grep -qF \"  3) command=($<TARGET_FILE:lbdem> run ${CASES}/column.toml --out ${EMIT}/Q0.5_n30 --set 'irrigation.rate = 0.5' 'packing.target_porosity = 0.30') \" ${EMITTED} && grep -qxF 'srun --mpi=\"$mpi\" --ntasks=2 --cpus-per-task=\"$threads\" \"\${command[@]}\" \"\${restart[@]}\" >> \"$log\" 2>&1' ${EMITTED} && grep -qx 'threads=\${SLURM_CPUS_PER_TASK:-3}' ${EMITTED} && grep -qx 'export OMP_NUM_THREADS=$threads' ${EMITTED} && grep -qF \"$<TARGET_FILE:lbdem> run ${CASES}/column.toml --out ${EMIT}/Q0.5_n30 --set 'irrigation.rate = 0.5' 'packing.target_porosity = 0.30'\" ${EMIT}/Q0.5_n30/command.sh && grep '^  3) ' ${EMITTED}")
lbdem_cli_test(sweep_slurm_syntax 0 "^syntax ok$" bash -c "bash -n ${EMITTED} && bash -n ${EMIT}/Q0.3_n35/command.sh && echo syntax ok")
lbdem_cli_test(sweep_slurm_no_task 2 "sweep.slurm: no case has array task 7 .0 to 4." env SLURM_ARRAY_TASK_ID=7 bash ${EMITTED})
set_tests_properties(cli.sweep_slurm_array cli.sweep_slurm_cases cli.sweep_slurm_command cli.sweep_slurm_syntax cli.sweep_slurm_no_task PROPERTIES FIXTURES_REQUIRED sweep_slurm)
# Refusals: one line naming the option and its value, exit 2; an earlier sweep's folder is kept.
lbdem_cli_one_line(sweep_emit_unknown 2 "^lbdem: error: --emit pbs: expected slurm" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit pbs --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_emit_ranks_zero 2 "^lbdem: error: --ranks 0: expected a whole number of MPI ranks per case from 1 to" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --ranks 0 --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_emit_threads_zero 2 "^lbdem: error: --threads 0: expected a whole number of OpenMP threads" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --threads 0 --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_emit_bad_time 2 "^lbdem: error: --time 1:30: expected a wall-time limit HH:MM:SS" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --time 1:30 --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_emit_bad_minutes 2 "^lbdem: error: --time 01:75:00: expected a wall-time limit HH:MM:SS" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --time 01:75:00 --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_emit_bad_partition 2 "^lbdem: error: --partition a.b: expected a Slurm partition name" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm "--partition=a b" --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_ranks_without_emit 2 "^lbdem: error: --ranks requires --emit" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --ranks 2 --out ${SCRATCH}/sweep_refused)
lbdem_cli_one_line(sweep_jobs_one_line 2 "^lbdem: error: --jobs 0: expected a whole number of cases from 1 to 64$" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --jobs 0)
lbdem_cli_test(sweep_emit_refused_nothing 0 "^nothing written$" bash -c "test ! -e ${SCRATCH}/sweep_refused && echo nothing written")
set_tests_properties(cli.sweep_emit_refused_nothing PROPERTIES DEPENDS "cli.sweep_emit_unknown;cli.sweep_emit_ranks_zero;cli.sweep_emit_threads_zero;cli.sweep_emit_bad_time;cli.sweep_emit_bad_minutes;cli.sweep_emit_bad_partition;cli.sweep_ranks_without_emit")
lbdem_cli_one_line(sweep_emit_not_empty 2 "^lbdem: error: .*column_sweep.toml: --out: .*/sweep_slurm: is not empty .*choose another --out or pass --overwrite$" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --threads 7 --out ${EMIT})
lbdem_cli_test(sweep_emit_kept 0 "^#SBATCH --cpus-per-task=3$" grep -x "#SBATCH --cpus-per-task=[0-9]*" ${EMITTED})
set_tests_properties(cli.sweep_emit_not_empty cli.sweep_emit_kept PROPERTIES FIXTURES_REQUIRED sweep_slurm)
set_tests_properties(cli.sweep_emit_kept PROPERTIES DEPENDS cli.sweep_emit_not_empty)
# --tabulate: the local sweep's folder gives its sweep.csv again, byte for byte; the two-case
# sweep emitted, tabulated before it ran (unfinished), its two array tasks run by bash with an
# srun that runs the command here, then tabulated: the local table but for the wall time.
lbdem_cli_test(sweep_tabulate_local 0 "^sweep: 2 cases, 0 failed. table" bash -c "rm -rf ${SCRATCH}/sweep_copy && cp -r ${SCRATCH}/sweep ${SCRATCH}/sweep_copy && rm ${SCRATCH}/sweep_copy/sweep.csv && $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --out ${SCRATCH}/sweep_copy --tabulate && cmp ${SCRATCH}/sweep/sweep.csv ${SCRATCH}/sweep_copy/sweep.csv")
file(WRITE ${SCRATCH}/fake_slurm/srun "#!/bin/bash\n# srun for the tests: runs its command once, here, without Slurm\nwhile true\ndo\n  case \"$1\" in\n    -*) shift ;;\n    *) break ;;\n  esac\ndone\nexec \"$@\"\n")
file(CHMOD ${SCRATCH}/fake_slurm/srun PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(EMIT2 ${SCRATCH}/sweep_emitted)
lbdem_cli_test(sweep_emit_run 0 "^sweep: 2 cases, 0 failed. table .*sweep_emitted/sweep.csv" bash -c "rm -rf ${EMIT2} && $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --emit slurm --out ${EMIT2} && grep -qx '#SBATCH --array=0-1' ${EMIT2}/sweep.slurm && ($<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --out ${EMIT2} --tabulate || test $? -eq 1) && grep -q '^Q0.5,unfinished,.*,not finished' ${EMIT2}/sweep.csv && SLURM_ARRAY_TASK_ID=0 PATH=${SCRATCH}/fake_slurm:$PATH bash ${EMIT2}/sweep.slurm && SLURM_ARRAY_TASK_ID=1 PATH=${SCRATCH}/fake_slurm:$PATH bash ${EMIT2}/sweep.slurm && grep -qx 0 ${EMIT2}/Q0.5/exit_status && grep -q '^done: ' ${EMIT2}/Q0.5/lbdem.log && $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --out ${EMIT2} --tabulate && diff <(cut -d, -f1-12,14- ${SCRATCH}/sweep/sweep.csv) <(cut -d, -f1-12,14- ${EMIT2}/sweep.csv)")
set_tests_properties(cli.sweep_tabulate_local cli.sweep_emit_run PROPERTIES FIXTURES_REQUIRED sweep_run)
# Slurm as emitted (issue 36): the array's tasks run by bash with an srun of the test's own
# (tests/cli/slurm_emitted.sh): srun --mpi=pmix and the threads sbatch gives, #SBATCH --mem from
# the memory estimate, a task submitted again continuing its case from its checkpoint or
# skipping a finished one, sweep.csv's outlet flux and error columns. A real Slurm:
# scripts/slurm_check.sh (docs/command_line.md).
foreach(check srun_line memory resubmit resume_run table)
  add_test(NAME cli.slurm_${check}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_emitted.sh ${check} $<TARGET_FILE:lbdem> ${CASES} ${SCRATCH})
  set_tests_properties(cli.slurm_${check} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}" TIMEOUT 300)
endforeach()
lbdem_cli_one_line(slurm_mem_refused 2 "^lbdem: error: --mem 4GB: expected a memory size for Slurm" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --emit slurm --mem 4GB --out ${SCRATCH}/sweep_refused_mem)
lbdem_cli_one_line(slurm_mem_without_emit 2 "^lbdem: error: --mem requires --emit" $<TARGET_FILE:lbdem> sweep ${CASES}/column_sweep.toml --mem 4G --out ${SCRATCH}/sweep_refused_mem)
lbdem_cli_test(slurm_mem_refused_nothing 0 "^nothing written$" bash -c "test ! -e ${SCRATCH}/sweep_refused_mem && echo nothing written")
set_tests_properties(cli.slurm_mem_refused_nothing PROPERTIES DEPENDS "cli.slurm_mem_refused;cli.slurm_mem_without_emit")
# A folder that cannot be made (its parent is a file): one line, exit 1.
lbdem_cli_one_line(sweep_emit_cannot_write 1 "^lbdem: error: .*/small_sweep.toml/out: cannot create the folder: Not a directory$" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --emit slurm --out ${SCRATCH}/small_sweep.toml/out)
lbdem_cli_one_line(sweep_tabulate_no_folder 2 "^lbdem: error: .*small_sweep.toml: --out: .*/sweep_never_emitted: no such folder" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --out ${SCRATCH}/sweep_never_emitted --tabulate)
lbdem_cli_test(no_steady_stop 0 "no steady-state stop .run.steady_tolerance = 0." $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/cavity_unsteady --overwrite --set run.end_time=0.1 run.steady_tolerance=0 output.vtk=false output.hdf5=false)
# A rate the bed cannot take at this lattice: one line, exit 1 (not the MPI_Abort banner).
lbdem_cli_test(irrigation_too_tight 1 "^lbdem: error: the irrigation's pressure inlet needs more than .* the bed is too tight" $<TARGET_FILE:lbdem> run ${CASES}/fixed_bed.toml --out ${SCRATCH}/too_tight --overwrite --quiet --set irrigation.rate=20 output.vtk=false output.hdf5=false)
lbdem_cli_test(check_column 0 "dt = 0.0015 s" $<TARGET_FILE:lbdem> check ${CASES}/column.toml)
lbdem_cli_test(check_pour_column 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/pour_column.toml)
lbdem_cli_test(check_pour_column_hooke 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/pour_column_hooke.toml)
lbdem_cli_test(run_pour_column 0 "per lattice step: LBM .* DEM .* .60 DEM steps." $<TARGET_FILE:lbdem> run ${CASES}/pour_column.toml --out ${SCRATCH}/pour --overwrite --set run.end_time=0.015 output.interval=0.015)

# The picture of a run (postprocess/plot_fields.py on the fixed bed's output).
set_tests_properties(cli.run_fixed_bed PROPERTIES FIXTURES_SETUP fixed_bed_run)
lbdem_cli_test(plot_fields 0 "plot_fields: wrote .*speed.png" /usr/bin/python3 ${PROJECT_SOURCE_DIR}/postprocess/plot_fields.py ${SCRATCH}/fixed_bed)
set_tests_properties(cli.plot_fields PROPERTIES FIXTURES_REQUIRED fixed_bed_run)
include(bad_input.cmake)

# Checkpoints, restarts, signals and divergence (tests/cli/restart.sh).
foreach(check fluid prescribed ranks duct3d refusals signal)
  add_test(NAME cli.restart_${check}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restart.sh ${check} $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES} ${SCRATCH})
  set_tests_properties(cli.restart_${check} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
endforeach()
set_tests_properties(cli.restart_ranks cli.restart_duct3d PROPERTIES LABELS "cli;mpi" PROCESSORS 2)
# Single-precision populations (tests/cli/precision.sh): lbdem check's warnings, a bitwise
# restart in single precision, a restart in the other precision refused, the default column in
# single precision against double.
foreach(check warnings restart refusals column)
  add_test(NAME cli.precision_${check}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/precision.sh ${check} $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES} ${SCRATCH})
  set_tests_properties(cli.precision_${check} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
endforeach()
set_tests_properties(cli.precision_restart PROPERTIES LABELS "cli;mpi" PROCESSORS 2)
set_tests_properties(cli.precision_column PROPERTIES PROCESSORS 2)
lbdem_cli_test(diverges 1 "the run diverged at step 100 .*density is .*not positive at node .*the last good state \\(step 0"
               $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/diverges --overwrite --quiet
               --set fluid.collision=bgk fluid.nu=1e-9 boundary.top.velocity=[0.029,0.0])

# lbdem bench in its quick form: it runs and writes the JSON it promises (no timing is checked).
add_test(NAME cli.bench_quick
         COMMAND bash -c "$<TARGET_FILE:lbdem> bench --quick --threads 1 --json ${SCRATCH}/bench.json && /usr/bin/python3 -c \"import json; j = json.load(open('${SCRATCH}/bench.json')); rows = j['results']; assert j['bandwidth_bytes_per_s'] > 0; assert sorted(set(r['case'] for r in rows)) == ['coupled', 'coupled3d', 'fluid', 'fluid3d', 'packed_bed', 'packed_bed3d', 'solute', 'solute3d', 'solute_bed', 'solute_bed3d'], rows; assert all(0.2 < r['covered_fraction'] < 0.6 for r in rows if r['case'] in ('solute_bed', 'solute_bed3d')); assert all(r['bytes_per_update'] == {'double': 90.0, 'single': 50.0}[r['precision']] for r in rows if r['case'] == 'solute'); assert all(r['bytes_per_update'] == {'double': 126.5, 'single': 70.5}[r['precision']] for r in rows if r['case'] == 'solute3d'); assert all(r['bytes_per_update'] == {'double': 144.0, 'single': 72.0}[r['precision']] for r in rows if r['case'] == 'fluid'); assert all(r['bytes_per_update'] == {'double': 304.0, 'single': 152.0}[r['precision']] for r in rows if r['case'] == 'fluid3d'); assert sorted(set((r['case'], r['precision']) for r in rows if r['case'] not in ('coupled', 'coupled3d'))) == sorted((c, p) for c in ('fluid', 'packed_bed', 'fluid3d', 'packed_bed3d', 'solute', 'solute_bed', 'solute3d', 'solute_bed3d') for p in ('double', 'single')), rows; assert all(0.3 < r['covered_fraction'] < 0.6 for r in rows if r['case'] == 'packed_bed3d'); assert all(r['particles'] == 150 for r in rows if r['case'] == 'coupled3d'); assert j['cpu'] and j['built_for'] in ('AVX-512', 'AVX2', 'AVX', 'SSE2'); assert all(r['nz'] > 1 for r in rows if r['case'] in ('fluid3d', 'packed_bed3d', 'coupled3d', 'solute3d', 'solute_bed3d')); assert all(r['team'] == r['threads'] for r in rows); assert all(r[k] > 0 for r in rows for k in ('nx', 'ny', 'ranks', 'threads', 'mlups', 'bytes_per_update', 'fraction_of_limit')); bw = {b['threads']: max(b['copy_bytes_per_s'], b['triad_bytes_per_s'], b['update_bytes_per_s']) for b in j['bandwidth_by_threads']}; assert all(abs(r['fraction_of_limit'] - r['mlups'] * 1e6 * r['bytes_per_update'] / bw[r['team']]) < 1e-9 * r['fraction_of_limit'] for r in rows); print('bench.json: %d rows' % len(rows))\"")
set_tests_properties(cli.bench_quick PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")

# The poured column coupled to LIGGGHTS for 100 lattice steps (6000 DEM steps, 90 disks in
# contact) on 1 and on 2 threads: the particles, the checkpoint and the fields are bitwise the
# same, as the band-ordered load sums promise (lbm/particle_loads.h), which lets the thread
# governor change a moving bed's team. With the loads summed per thread the particle files
# differed after these 100 steps.
add_test(NAME cli.coupled_threads_bitwise
         COMMAND bash -c "set -e; for t in 1 2; do $<TARGET_FILE:lbdem> run ${CASES}/pour_column.toml --out ${SCRATCH}/coupled_threads_$t --overwrite --quiet --set run.end_time=0.15 output.interval=0.15 parallel.threads=$t; done; for f in particles_00000100.vtp fields_00000100.vti checkpoint_00000100/particles.csv; do cmp ${SCRATCH}/coupled_threads_1/$f ${SCRATCH}/coupled_threads_2/$f; done; echo bitwise the same on 1 and 2 threads")
set_tests_properties(cli.coupled_threads_bitwise PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2)

# Runs stopped in any phase and continued (tests/cli/resume.sh): the tracer test stopped by a
# signal or killed and continued bitwise, the leach likewise, a restart with nothing left to
# run, state.json's own checksum, sweeps that are restarted or signalled, sweep case names.
foreach(check tracer_signal tracer_killed tracer_ranks leach_signal leach_ranks nothing_left state_json sweep_restart sweep_signal sweep_names)
  add_test(NAME cli.resume_${check}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh ${check} $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES} ${SCRATCH})
  set_tests_properties(cli.resume_${check} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}" TIMEOUT 300)
endforeach()
set_tests_properties(cli.resume_tracer_ranks cli.resume_leach_ranks PROPERTIES LABELS "cli;mpi"
                     PROCESSORS 2)

# The velocity written inside the particles: the solid's own in the cells wholly inside one
# (fixed beds at rest, a settling sphere at V + omega x r), read with h5py and VTK; the particle
# files kept without VTK output (tests/cli/solid_velocity.py).
add_test(NAME cli.solid_velocity
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/solid_velocity.py $<TARGET_FILE:lbdem> ${CASES} ${SCRATCH})
set_tests_properties(cli.solid_velocity PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")

# Every checksummed file of a checkpoint (lattice, particles, mapped solid, loads, tracer,
# LIGGGHTS' restart, state.json itself) with one bit changed and its size kept: refused, exit 2,
# naming the file (tests/cli/checksums.sh).
foreach(kind fixed_bed tracer coupled)
  add_test(NAME cli.checksums_${kind}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checksums.sh ${kind} $<TARGET_FILE:lbdem> ${CASES} ${SCRATCH})
  set_tests_properties(cli.checksums_${kind} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
endforeach()

# Checkpoints and restarts of runs coupled to LIGGGHTS (tests/cli/restart_coupled.sh).
add_test(NAME cli.restart_coupled
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restart_coupled.sh $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES} ${SCRATCH})
set_tests_properties(cli.restart_coupled PROPERTIES LABELS "cli;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2 TIMEOUT 300)

# Data safety, batches and I/O errors (tests/cli/hardening.sh): a full disk, damaged
# checkpoints, changed inputs on restart, --overwrite and its MANIFEST, a failed sweep case,
# output folders that cannot be written. The checks that mount a tmpfs skip without root.
foreach(check full_disk damaged inputs overwrite sweep out_folder)
  add_test(NAME cli.hardening_${check}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hardening.sh ${check} $<TARGET_FILE:lbdem> ${CASES} ${SCRATCH})
  set_tests_properties(cli.hardening_${check} PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}" SKIP_RETURN_CODE 77)
endforeach()

# 3D image stacks written by other programs (nibabel, pydicom, tifffile, PIL): lbdem image-packing
# finds the known spheres of each (tests/cli/image_stacks.py).
add_test(NAME cli.image_stacks COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/image_stacks.py $<TARGET_FILE:lbdem>)
set_tests_properties(cli.image_stacks PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}" TIMEOUT 300)
# A fixed bed with a clump (particles.file's clump column): the clump's summed load and torque
# about its centre, its checkpoint and bitwise restart, its spheres one body at R_h
# (tests/cli/clump_bed.py).
add_test(NAME cli.clump_bed
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/clump_bed.py $<TARGET_FILE:lbdem> ${CASES} ${SCRATCH}/clump_bed)
set_tests_properties(cli.clump_bed PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}")
# A bed straight from a scan's voxels (packing.source = "voxels") on stacks written by nibabel:
# the sphere bed's permeability at 2 and 4 voxels per spacing, the scan's porosity, solid
# fractions, a dark solid, 2 ranks, a restart, a tracer, and stacks refused
# (tests/cli/voxel_bed.py).
add_test(NAME cli.voxel_bed
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/voxel_bed.py $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES} ${SCRATCH}/voxel_bed)
set_tests_properties(cli.voxel_bed PROPERTIES LABELS "cli;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2 TIMEOUT 300)
# Damaged or inconsistent stacks (a corrupt PNG slice, truncated NIfTI / DICOM / TIFF, voxel sizes
# that are none, NaN voxels, ...) are refused in one line naming the file, also by check, run and
# mpirun -np 2 run (tests/cli/damaged_stacks.py).
add_test(NAME cli.damaged_stacks
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/damaged_stacks.py $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES})
set_tests_properties(cli.damaged_stacks PROPERTIES LABELS "cli;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2 TIMEOUT 300)

# Cases that cannot be right (3D hardening): refused by `check` with one line, exit 2, naming the
# file and particle or the key. Spheres outside the column's wall (domain.cylinder_diameter = 20 mm
# about x = y = 11 mm in pipe3d) or cut by it, as the box's walls are refused.
file(WRITE ${BAD}/outside_cylinder.csv "id,x,y,z,r\n1,0.002,0.002,0.015,0.0015\n")
file(WRITE ${BAD}/cut_by_cylinder.csv "id,x,y,z,r\n1,0.011,0.0195,0.015,0.002\n")
file(WRITE ${BAD}/inside_cylinder.csv "id,x,y,z,r\n1,0.011,0.011,0.015,0.002\n")
lbdem_cli_one_line(sphere_outside_cylinder 2 "^lbdem: error: .*outside_cylinder.csv: particle 1: the sphere .* is wholly outside the column's wall" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set particles.file=${BAD}/outside_cylinder.csv)
lbdem_cli_one_line(sphere_cut_by_cylinder 2 "^lbdem: error: .*cut_by_cylinder.csv: particle 1: the sphere .* is cut by the column's wall .*centre lies 0.0085 m off the axis, at most 0.008 m" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set particles.file=${BAD}/cut_by_cylinder.csv)
lbdem_cli_test(sphere_inside_cylinder 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set particles.file=${BAD}/inside_cylinder.csv)
# An inlet that the flow does not cross: a tracer on a wall (the duct's front face), a tracer or
# an irrigation on a face outside the column's wall (pipe3d's left face, 1 mm of solid away).
lbdem_cli_one_line(tracer_side_wall 2 "^lbdem: error: .*duct3d.toml: tracer.side: \"front\": the front side is a wall" $<TARGET_FILE:lbdem> check ${CASES}/duct3d.toml --set tracer.side=front)
lbdem_cli_one_line(tracer_side_outlet_wall 2 "^lbdem: error: .*duct3d.toml: tracer.side: \"back\": the front side, its outlet, is a wall" $<TARGET_FILE:lbdem> check ${CASES}/duct3d.toml --set tracer.side=back boundary.back.type=pressure boundary.back.pressure=0.0)
lbdem_cli_one_line(tracer_side_outside_cylinder 2 "^lbdem: error: .*pipe3d_tracer.toml: tracer.side: \"left\": the face normal to x lies outside the column's wall" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d_tracer.toml --set tracer.side=left)
lbdem_cli_one_line(irrigation_side_outside_cylinder 2 "^lbdem: error: .*pipe3d.toml: irrigation.side: \"left\": the face normal to x lies outside the column's wall" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set irrigation.rate=3.2e-3 irrigation.side=left)
lbdem_cli_test(tracer_side_duct 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/duct3d.toml --set tracer.side=left)
lbdem_cli_one_line(pressure_side_outside_cylinder 2 "^lbdem: error: .*pipe3d.toml: boundary.left.type: \"pressure\": the left face is normal to x and lies outside the column's wall" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set boundary.left.type=pressure boundary.left.pressure=0.0)
# Prescribed motion (x_0 + v t, no DEM) that leaves the fluid within the run or drives two spheres
# through each other: fixed_bed3d's 8 mm box, a sphere of r = 1 mm from x = 4 mm at 0.1 mm/s reaches
# the wall at x = 8 mm after 30 s; two closing at 0.2 mm/s from 4 mm apart overlap by half a radius
# after 12.5 s; through the periodic face x = 8 mm, a sphere at 6 mm reaches the image of one at
# 1.2 mm (9.2 mm) so after 17 s. A slow sphere that stays clear is accepted.
file(WRITE ${BAD}/moving_out.csv "id,x,y,z,r,vx\n1,0.004,0.004,0.008,0.001,0.0001\n")
file(WRITE ${BAD}/moving_pair.csv "id,x,y,z,r,vx\n1,0.002,0.004,0.008,0.001,0.0001\n2,0.006,0.004,0.008,0.001,-0.0001\n")
file(WRITE ${BAD}/moving_periodic.csv "id,x,y,z,r,vx\n1,0.006,0.004,0.008,0.001,0.0001\n2,0.0012,0.004,0.008,0.001,0\n")
file(WRITE ${BAD}/moving_clear.csv "id,x,y,z,r,vx\n1,0.004,0.004,0.008,0.001,0.00001\n")
file(WRITE ${BAD}/moving_cylinder.csv "id,x,y,z,r,vx,vy\n1,0.011,0.011,0.015,0.002,0.0001,0.0001\n")
lbdem_cli_one_line(prescribed_leaves_box 2 "^lbdem: error: .*moving_out.csv: particle 1: moving as prescribed at .0.0001, 0, 0. m/s .* reaches the wall at x = 0.008 m at t = 30 s, within the run .run.end_time = 200 s." $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD}/moving_out.csv particles.motion=prescribed)
lbdem_cli_one_line(prescribed_leaves_cylinder 2 "^lbdem: error: .*moving_cylinder.csv: particle 1: moving as prescribed .* reaches the column's wall .* at t = 56.57 s" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set particles.file=${BAD}/moving_cylinder.csv particles.motion=prescribed)
lbdem_cli_one_line(prescribed_pair_overlap 2 "^lbdem: error: .*moving_pair.csv: particles 1 and 2: moving as prescribed .* overlap by more than 0.5 of the smaller radius at t = 12.5 s" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD}/moving_pair.csv particles.motion=prescribed run.end_time=20)
lbdem_cli_one_line(prescribed_periodic_overlap 2 "^lbdem: error: .*moving_periodic.csv: particles 1 and 2: moving as prescribed .* at t = 17 s" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD}/moving_periodic.csv particles.motion=prescribed boundary.left.type=periodic boundary.right.type=periodic)
lbdem_cli_test(prescribed_stays_clear 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD}/moving_clear.csv particles.motion=prescribed)
lbdem_cli_test(prescribed_through_periodic_face 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD}/moving_out.csv particles.motion=prescribed boundary.left.type=periodic boundary.right.type=periodic)
# fixed_bed3d's spheres as a packing grown at their centres (relax_time = 0) to a porosity of 0.3:
# radii x 1.5, 11 of the 15 moved in clear of the box's walls; the packing line gives the union's
# porosity (overlaps counted once) beside the sum's.
file(WRITE ${SCRATCH}/grown_bed3d.toml "[domain]\ndimension = 3\ndx = 2.5e-4\nwidth = 0.008\nheight = 0.008\ndepth = 0.016\n[fluid]\nnu = 1.0e-6\ntau = 0.8\n[boundary.front]\ntype = \"pressure\"\npressure = 0.005\n[boundary.back]\ntype = \"pressure\"\npressure = 0.0\n[packing]\nsource = \"file\"\nfile = \"${CASES}/fixed_bed3d_particles.csv\"\ntarget_porosity = 0.3\nrelax_time = 0.0\n[run]\nmax_steps = 2\n[output]\nvtk = false\nhdf5 = false\n")
lbdem_cli_test(grown_bed3d_inside_walls 0 "packing: 15 spheres, porosity 0.300. of the contact radii, .*. of their union .overlaps counted once. 0.4[0-9]+ and .*, 11 of them moved in clear of the walls after growing" $<TARGET_FILE:lbdem> run ${SCRATCH}/grown_bed3d.toml --out ${SCRATCH}/grown_bed3d --overwrite)
# A column diameter other than the cylinder's, in a 3D case irrigated through the cylinder; the
# same diameter is accepted. A particle file with its header and no particle (a bed of none).
file(WRITE ${BAD}/header_only.csv "# no particles below\nid,x,y,z,r\n")
lbdem_cli_one_line(column_diameter_not_cylinder 2 "^lbdem: error: .*pipe3d.toml: irrigation.column_diameter: 0.06 m disagrees with domain.cylinder_diameter = 0.02 m" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set irrigation.rate=3.2e-3 irrigation.column_diameter=0.06)
lbdem_cli_test(column_diameter_of_cylinder 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d.toml --set irrigation.rate=3.2e-3 irrigation.column_diameter=0.02)
lbdem_cli_one_line(particles_header_only 2 "^lbdem: error: .*header_only.csv: the particle file has a header and no particles" $<TARGET_FILE:lbdem> check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD}/header_only.csv)
lbdem_cli_one_line(packing_file_header_only 2 "^lbdem: error: .*header_only.csv: the particle file has a header and no particles" $<TARGET_FILE:lbdem> check ${SCRATCH}/grown_bed3d.toml --set packing.file=${BAD}/header_only.csv)
# A tracer.duration under two tracer steps (the breakthrough curve needs two samples): of the
# tracer.time_step given, or of the least step the default can be (0.05 dx^2 / (max_grid_peclet D)
# = 0.25 s in pipe3d_tracer); two steps are accepted.
lbdem_cli_one_line(tracer_duration_one_step 2 "^lbdem: error: .*pipe3d_tracer.toml: tracer.duration: 1 s is under two tracer steps of tracer.time_step = 0.8 s .*use at least 1.6 s$" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d_tracer.toml --set tracer.duration=1 tracer.time_step=0.8)
lbdem_cli_one_line(tracer_duration_under_least_step 2 "^lbdem: error: .*pipe3d_tracer.toml: tracer.duration: 0.2 s is under two tracer steps .* at least 0.5 s here.* use at least 1 s" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d_tracer.toml --set tracer.duration=0.2)
lbdem_cli_test(tracer_duration_two_steps 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/pipe3d_tracer.toml --set tracer.duration=1.6 tracer.time_step=0.8)
# Without tracer.time_step the step is chosen from the flow (2.5 s in pipe3d_tracer, its peak
# 2e-5 m/s crossing 0.05 mm): 3 s is one step, refused once the flow is known, naming the key.
lbdem_cli_one_line(tracer_duration_one_flow_step 2 "^lbdem: error: .*pipe3d_tracer.toml: tracer.duration: 3 s is under two tracer steps of 5.0[0-9]* s .*use at least 10.0[0-9]* s$" $<TARGET_FILE:lbdem> run ${CASES}/pipe3d_tracer.toml --out ${SCRATCH}/tracer_one_step --overwrite --quiet --set tracer.duration=3 output.vtk=false output.hdf5=false)
# Two spheres of r = 0.5 mm at x = 0.2 and 2.3 mm in a 2.4 mm box, periodic along x: 0.3 mm apart
# through the face, an overlap of 1.4 radii, refused as the same pair 0.3 mm apart inside the box
# is; 1.2 mm apart either way round (x = 0.6 and 1.8 mm), they are accepted.
file(WRITE ${BAD}/periodic_pair.csv "id,x,y,z,r\n1,0.0002,0.0012,0.0012,0.0005\n2,0.0023,0.0012,0.0012,0.0005\n")
file(WRITE ${BAD}/inside_pair.csv "id,x,y,z,r\n1,0.0009,0.0012,0.0012,0.0005\n2,0.0012,0.0012,0.0012,0.0005\n")
file(WRITE ${BAD}/periodic_apart.csv "id,x,y,z,r\n1,0.0006,0.0012,0.0012,0.0005\n2,0.0018,0.0012,0.0012,0.0005\n")
file(WRITE ${SCRATCH}/periodic_pair.toml "[domain]\ndimension = 3\ndx = 1e-4\nwidth = 0.0024\nheight = 0.0024\ndepth = 0.0024\n[fluid]\nnu = 1e-6\ntau = 0.8\n[boundary.left]\ntype = \"periodic\"\n[boundary.right]\ntype = \"periodic\"\n[particles]\nfile = \"${BAD}/periodic_pair.csv\"\n[run]\nmax_steps = 10\n")
lbdem_cli_one_line(overlap_across_periodic_face 2 "^lbdem: error: .*periodic_pair.csv: particles 1 and 2: the spheres overlap by 1.4 of the smaller radius" $<TARGET_FILE:lbdem> check ${SCRATCH}/periodic_pair.toml)
lbdem_cli_one_line(overlap_inside_periodic_box 2 "^lbdem: error: .*inside_pair.csv: particles 1 and 2: the spheres overlap by 1.4 of the smaller radius" $<TARGET_FILE:lbdem> check ${SCRATCH}/periodic_pair.toml --set particles.file=${BAD}/inside_pair.csv)
lbdem_cli_test(apart_in_periodic_box 0 "valid" $<TARGET_FILE:lbdem> check ${SCRATCH}/periodic_pair.toml --set particles.file=${BAD}/periodic_apart.csv)

# Memory limits and command-line messages (3D hardening)
# A batch job's memory limit (tests/cli/memory_cgroup.sh): inside a 1 GiB memory cgroup, the 3D
# column's check and run are refused (exit 2, one line naming the cgroup's limit) before
# anything is allocated, and the spacing the refusal suggests passes there. Skips (77) where no
# cgroup can be made.
add_test(NAME cli.memory_cgroup_limit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/memory_cgroup.sh $<TARGET_FILE:lbdem> ${CASES} ${SCRATCH})
set_tests_properties(cli.memory_cgroup_limit PROPERTIES LABELS cli ENVIRONMENT "${LBDEM_MPI_ENV}" SKIP_RETURN_CODE 77)
# Command-line mistakes of every command: one line, "lbdem: error: ...", naming the option and its
# value (or what is missing), exit 2.
set(IMAGE ${CMAKE_CURRENT_SOURCE_DIR}/data/black.png)
lbdem_cli_one_line(usage_no_command 2 "^lbdem: error: a command is required: run, check, sweep, bench or image-packing .lbdem --help.$" $<TARGET_FILE:lbdem>)
lbdem_cli_one_line(usage_run_no_case 2 "^lbdem: error: run: case is required .lbdem run --help.$" $<TARGET_FILE:lbdem> run)
lbdem_cli_one_line(usage_check_no_case 2 "^lbdem: error: check: case is required .lbdem check --help.$" $<TARGET_FILE:lbdem> check)
lbdem_cli_one_line(usage_run_unknown_option 2 "^lbdem: error: run: The following argument was not expected: --bogus .lbdem run --help.$" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --bogus)
lbdem_cli_one_line(usage_pixel_size_not_a_number 2 "^lbdem: error: --pixel-size: abc: expected a number, the pixel size in metres .lbdem image-packing --help.$" $<TARGET_FILE:lbdem> image-packing ${IMAGE} --pixel-size abc)
lbdem_cli_one_line(usage_threshold_not_a_number 2 "^lbdem: error: --threshold: nan: expected a number" $<TARGET_FILE:lbdem> image-packing ${IMAGE} --pixel-size 1e-4 --threshold nan)
lbdem_cli_one_line(usage_image_method 2 "^lbdem: error: --method: circles: expected one of distance, hough" $<TARGET_FILE:lbdem> image-packing ${IMAGE} --pixel-size 1e-4 --method circles)
lbdem_cli_one_line(usage_image_no_image 2 "^lbdem: error: image-packing: image is required" $<TARGET_FILE:lbdem> image-packing --pixel-size 1e-4)
lbdem_cli_one_line(usage_bench_threads_negative 2 "^lbdem: error: --threads: -1: expected a whole number of threads per rank .0: automatic. from 0 to 1024 .lbdem bench --help.$" $<TARGET_FILE:lbdem> bench --threads -1)
lbdem_cli_one_line(usage_bench_threads_list 2 "^lbdem: error: --threads: two: expected a whole number" $<TARGET_FILE:lbdem> bench --threads 1,two)
lbdem_cli_one_line(usage_bench_seconds_zero 2 "^lbdem: error: --seconds: 0: expected a positive number of seconds" $<TARGET_FILE:lbdem> bench --seconds 0)
lbdem_cli_one_line(usage_bench_unknown_case 2 "^lbdem: error: --cases: fluid4d: expected one of fluid, packed_bed, fluid3d, packed_bed3d, coupled, coupled3d" $<TARGET_FILE:lbdem> bench --cases fluid,fluid4d)
lbdem_cli_one_line(usage_bench_precision 2 "^lbdem: error: --precision: half: expected one of double, single .lbdem bench --help.$" $<TARGET_FILE:lbdem> bench --precision half)
# An --out whose folder or file name is longer than NAME_MAX (255 bytes here), or whose path is
# longer than PATH_MAX: one line naming --out and the reason, exit 2, nothing made.
string(REPEAT "a" 300 NAME300)
string(REPEAT "b" 253 NAME253)
string(REPEAT "c" 250 NAME250)
set(DEEP ${SCRATCH})
foreach(level RANGE 16)
  string(APPEND DEEP "/${NAME250}")
endforeach()
set(LONG_NAME "the name .a{24}[.][.][.]a{8}. is 300 bytes, more than the 255 a file or folder name may have here .NAME_MAX.$")
lbdem_cli_one_line(out_name_too_long_run 2 "^lbdem: error: .*cavity.toml: --out: .*/${NAME300}: ${LONG_NAME}" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${SCRATCH}/${NAME300} --quiet --set run.end_time=0.1)
lbdem_cli_one_line(out_name_too_long_sweep 2 "^lbdem: error: .*small_sweep.toml: --out: .*/${NAME300}/x: ${LONG_NAME}" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --out ${SCRATCH}/${NAME300}/x)
lbdem_cli_one_line(out_name_too_long_emit 2 "^lbdem: error: .*small_sweep.toml: --out: .*: ${LONG_NAME}" $<TARGET_FILE:lbdem> sweep ${SCRATCH}/small_sweep.toml --emit slurm --out ${SCRATCH}/${NAME300})
lbdem_cli_one_line(out_name_too_long_image 2 "^lbdem: error: .*black.png: --out: .*: ${LONG_NAME}" $<TARGET_FILE:lbdem> image-packing ${IMAGE} --pixel-size 1e-4 --out ${SCRATCH}/${NAME300})
lbdem_cli_one_line(out_name_too_long_with_tmp 2 "^lbdem: error: .*black.png: --out: .*: the name .b{24}[.][.][.]b{8}. is 253 bytes and 257 with the temporary name it is written under, more than the 255 .*NAME_MAX.$" $<TARGET_FILE:lbdem> image-packing ${IMAGE} --pixel-size 1e-4 --out ${SCRATCH}/${NAME253})
lbdem_cli_one_line(out_path_too_long_run 2 "^lbdem: error: .*cavity.toml: --out: .*: [0-9]+ bytes as an absolute path and [0-9]+ with the names written in it, more than the 4095 a path may have here .PATH_MAX.$" $<TARGET_FILE:lbdem> run ${CASES}/cavity.toml --out ${DEEP} --quiet --set run.end_time=0.1)
lbdem_cli_test(out_too_long_nothing_made 0 "^nothing made$" bash -c "test ! -e ${SCRATCH}/${NAME300} && test ! -e ${SCRATCH}/${NAME250} && test ! -e ${SCRATCH}/${NAME253} && echo nothing made")
set_tests_properties(cli.out_too_long_nothing_made PROPERTIES DEPENDS "cli.out_name_too_long_run;cli.out_name_too_long_sweep;cli.out_name_too_long_emit;cli.out_name_too_long_image;cli.out_name_too_long_with_tmp;cli.out_path_too_long_run")

# A user's own LIGGGHTS deck (issue 36): what the pre-flight check of `lbdem check` refuses
# (one line, exit 2) and warns of in a deck that is not one of the shipped ones, and the
# worked adaptation of LIGGGHTS' packing tutorial (cases/user_deck3d.toml) run.
set(USER_DECKS ${CMAKE_CURRENT_BINARY_DIR}/user_decks)
file(READ ${PROJECT_SOURCE_DIR}/liggghts_inputs/single_disk.lmp USER_DISK)
file(READ ${PROJECT_SOURCE_DIR}/liggghts_inputs/single_sphere.lmp USER_SPHERE)
file(READ ${PROJECT_SOURCE_DIR}/liggghts_inputs/pour_cylinder3d.lmp USER_POUR)
string(REPLACE "timestep        \${dt_dem}" "timestep 2e-6" USER_TEXT "${USER_DISK}")
file(WRITE ${USER_DECKS}/own_timestep.lmp "${USER_TEXT}")
string(REPLACE "fix             integrate all nve/sphere" "" USER_TEXT "${USER_DISK}")
file(WRITE ${USER_DECKS}/no_integrator.lmp "${USER_TEXT}")
string(REPLACE "\${x0}" "\${foo}" USER_TEXT "${USER_DISK}")
file(WRITE ${USER_DECKS}/foo.lmp "${USER_TEXT}")
string(REPLACE "dimension       3" "" USER_TEXT "${USER_SPHERE}")
file(WRITE ${USER_DECKS}/no_dimension3d.lmp "${USER_TEXT}")
string(REPLACE "fix             lb all couple/lb/onetoone" "" USER_TEXT "${USER_POUR}")
file(WRITE ${USER_DECKS}/pour_no_coupling.lmp "${USER_TEXT}")
# A deck of its own gravity, material, density and box (lines 4-10) that reads only ${dt_dem}.
file(WRITE ${USER_DECKS}/own_values.lmp "units si\ndimension 2\natom_style granular\nboundary f f p\nregion box block 0 0.02 0 0.06 -0.5 0.5 units box\ncreate_box 1 box\nfix m1 all property/global youngsModulus peratomtype 5e6\nfix m2 all property/global poissonsRatio peratomtype 0.45\nfix m3 all property/global coefficientRestitution peratomtypepair 1 0.3\nfix m4 all property/global coefficientFriction peratomtypepair 1 0.3\npair_style gran model hertz tangential history\npair_coeff * *\ntimestep \${dt_dem}\nfix grav all gravity 9.81 vector 0 -1 0\ncreate_atoms 1 single 0.01 0.03 0 units box\nset atom 1 diameter 0.004 density 2500\nfix lb all couple/lb/onetoone\nfix integrate all nve/sphere\nfix two_d all enforce2d\n")
# The README's "running a deck by hand": a driver that gives the variables defaults and
# includes the shipped deck.
file(WRITE ${USER_DECKS}/driver.lmp "variable x0 index 0.01\nvariable y0 index 0.03\nvariable d index 0.004\ninclude ${PROJECT_SOURCE_DIR}/liggghts_inputs/single_disk.lmp\n")
lbdem_cli_one_line(user_deck_timestep 2 "^lbdem: error: .*settling_disk.toml: dem.deck: .*own_timestep.lmp:[0-9]+: timestep 2e-6: the deck steps the DEM by 2e-06 s, the case by dem.dt = 1e-05 s" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/own_timestep.lmp)
lbdem_cli_test(user_deck_timestep_dt 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/own_timestep.lmp dem.dt=2e-6)
lbdem_cli_one_line(user_deck_no_integrator 2 "^lbdem: error: .*dem.deck: .*no_integrator.lmp:[0-9]+: no integrator in the deck: LIGGGHTS would move no particle" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/no_integrator.lmp)
lbdem_cli_one_line(user_deck_missing_variable 2 "^lbdem: error: .*dem.deck: .*foo.lmp:[0-9]+: .\\{foo\\}: no such variable: .* set it in the case file as dem.variables.foo = VALUE$" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/foo.lmp)
lbdem_cli_test(user_deck_variable_set 0 "valid" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/foo.lmp dem.variables.foo=0.01)
lbdem_cli_test(user_deck_ignored_keys 0 "^lbdem: warning: dem.deck: .*own_values.lmp: the deck ignores these case keys .*dem.gravity: the deck sets its own gravity \\(line 14\\) and never uses .\\{gx\\}, .\\{gy\\}. dem.density: the deck sets its own particle density \\(line 16\\).*. dem.young, dem.poisson, dem.restitution, dem.friction: the deck sets its own contact material \\(line 7\\).*. domain.width, domain.height: the deck sets its own box \\(line 5\\)" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/own_values.lmp)
# The shipped decks read every variable of the case: no warning of the deck check.
lbdem_cli_test(user_deck_shipped_no_warning 0 "^no warning$" bash -c "for c in settling_disk settling_sphere pour_column pour_column_hooke pour_cylinder3d column3d user_deck3d
 do $<TARGET_FILE:lbdem> check ${CASES}/$c.toml 2>&1 >/dev/null | grep -E 'warning: (dem|packing).deck' && exit 1
 done
 echo no warning")
lbdem_cli_test(user_deck_driver 0 "settling_disk.toml: valid" $<TARGET_FILE:lbdem> check ${CASES}/settling_disk.toml --set dem.deck=${USER_DECKS}/driver.lmp)
lbdem_cli_test(user_deck_3d_no_dimension 0 "settling_sphere.toml: valid" $<TARGET_FILE:lbdem> check ${CASES}/settling_sphere.toml --set dem.deck=${USER_DECKS}/no_dimension3d.lmp)
lbdem_cli_test(user_deck_pour_only 0 "column3d.toml: valid" $<TARGET_FILE:lbdem> check ${CASES}/column3d.toml --set packing.deck=${USER_DECKS}/pour_no_coupling.lmp)
# The worked example: the packing tutorial grown and relaxed by LIGGGHTS, then coupled; its
# dumps are in the run folder (${run_dir}), up to the coupled run's last DEM step
# (25001 steps of the deck and 20 lattice steps of 100).
lbdem_cli_test(user_deck_run 0 "^packing_27000.dump$" bash -c "rm -rf ${SCRATCH}/user_deck3d && $<TARGET_FILE:lbdem> run ${CASES}/user_deck3d.toml --out ${SCRATCH}/user_deck3d --set run.end_time=0.02 output.interval=0.01 >/dev/null && ls ${SCRATCH}/user_deck3d | grep -x packing_27000.dump")

# The leach end to end on the fixed bed (tests/cli/leach_run.py): its balances at every step, a
# curve to full extraction, 2 ranks against 1, the species' fields and the particles' conversion
# read with h5py and VTK.
add_test(NAME cli.leach_run
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/leach_run.py $<TARGET_FILE:lbdem> ${MPIEXEC_EXECUTABLE} ${CASES} ${SCRATCH})
set_tests_properties(cli.leach_run PROPERTIES LABELS "cli;mpi" ENVIRONMENT "${LBDEM_MPI_ENV}" PROCESSORS 2 TIMEOUT 300)

# The shrinking-particle leach (tests/cli/leach_settling.py): 14 soluble disks poured by LIGGGHTS,
# the bed settled and the flow solved again after every leach step; the balances, the mineral
# with the fines, the falling bed and rising permeability, the quasi-steady check with the bed
# settling, a SIGTERM and --restart giving the uninterrupted curve bitwise.
add_test(NAME cli.leach_settling
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/leach_settling.py $<TARGET_FILE:lbdem> ${CMAKE_CURRENT_SOURCE_DIR}/data/settling_leach.toml ${SCRATCH})
set_tests_properties(cli.leach_settling PROPERTIES LABELS "cli" PROCESSORS 2 TIMEOUT 600)
