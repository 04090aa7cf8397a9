# Bad input, refused before the run starts (issue 8): exit status 2 and one message naming the
# file, the key or line, the value and what is allowed. Included at the end of
# tests/cli/CMakeLists.txt (EXPECT, CASES, SCRATCH and lbdem_cli_test come from there); the
# cases that file already covers (a misspelt key, tau <= 0.5, non-whole DEM sub-cycling,
# particles outside the domain, on a wall or under 2 cells, a deck without the coupling fix, a
# missing case, particle file or deck, an output folder holding an earlier run) are not repeated.
# Most use `lbdem check CASE --set key=value` (no run). In the patterns "." stands for ";",
# which CMake would take as a list separator.
set(LBDEM ${PROJECT_BINARY_DIR}/lbdem)
set(BAD_INPUT ${CMAKE_CURRENT_BINARY_DIR}/bad_input)
set(CLI_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)  # black.png, white.png: uniform 32 x 24 images
file(MAKE_DIRECTORY ${BAD_INPUT})
file(WRITE ${BAD_INPUT}/syntax_error.toml
     "[domain]\ndx = 1e-3\nwidth = 0.01\nheight = 0.01\n\n[fluid]\nnu = 1e-6\ntau = = 0.8\n")
file(WRITE ${BAD_INPUT}/unknown_column.csv "id,x,y,r,z\n1,0.01,0.02,0.002,1\n")
file(WRITE ${BAD_INPUT}/duplicate_column.csv "id,x,y,r,x\n1,0.01,0.02,0.002,0.01\n")
file(WRITE ${BAD_INPUT}/short_row.csv "id,x,y,r\n1,0.01,0.02\n")
file(WRITE ${BAD_INPUT}/no_header.csv "# a comment and nothing else\n")
file(WRITE ${BAD_INPUT}/not_an_image.png "this is text, not a PNG\n")
file(WRITE ${BAD_INPUT}/empty.png "")
# 3D image stacks: a NIfTI of text, a folder whose .dcm file is no DICOM, a folder of notes.
file(WRITE ${BAD_INPUT}/not_a_volume.nii "this is text, not a NIfTI volume\n")
file(MAKE_DIRECTORY ${BAD_INPUT}/not_dicom ${BAD_INPUT}/no_slices)
file(WRITE ${BAD_INPUT}/not_dicom/slice.dcm "this is text, not DICOM\n")
file(WRITE ${BAD_INPUT}/no_slices/notes.txt "no slices here\n")

function(bad_input name pattern)
  lbdem_cli_test(input_${name} 2 "${pattern}" ${ARGN})
endfunction()

# Wrong types: the key, the value as typed and its type, and the type expected.
bad_input(string_for_number "cavity.toml: fluid.tau: expected a number, got a string \"abc\""
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.tau=abc)
bad_input(float_for_integer "cavity.toml: run.max_steps: expected an integer, got a number 1.5"
          ${LBDEM} check ${CASES}/cavity.toml --set run.max_steps=1.5)
bad_input(table_for_number "cavity.toml: fluid.tau: expected a number, got a table \\{ value = 0.8 \\}"
          ${LBDEM} check ${CASES}/cavity.toml --set "fluid.tau={ value = 0.8 }")
bad_input(number_for_table "cavity.toml: fluid: expected a table \\[fluid\\], got an integer 3"
          ${LBDEM} check ${CASES}/cavity.toml --set fluid=3)
bad_input(number_for_boolean "cavity.toml: output.vtk: expected true or false, got an integer 1"
          ${LBDEM} check ${CASES}/cavity.toml --set output.vtk=1)
bad_input(number_for_array "cavity.toml: fluid.body_acceleration: expected an array of 2 numbers, got an integer 1"
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.body_acceleration=1)
bad_input(number_for_choice "cavity.toml: fluid.collision: expected one of \"bgk\", \"trt\", got an integer 3"
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.collision=3)
bad_input(bad_choice "cavity.toml: fluid.collision: \"mrt\" is not one of \"bgk\", \"trt\""
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.collision=mrt)
bad_input(bad_precision "cavity.toml: fluid.precision: \"half\" is not one of \"double\", \"single\""
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.precision=half)
bad_input(bad_equilibrium
          "cavity.toml: fluid.equilibrium: \"linear\" is not one of \"compressible\", \"incompressible\""
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.equilibrium=linear)
bad_input(bad_tracer_diffusivity "cavity.toml: tracer.diffusivity: -1 must be positive"
          ${LBDEM} check ${CASES}/cavity.toml --set tracer.diffusivity=-1)
bad_input(tracer_without_side "cavity.toml: tracer.side: not given, and the case has no irrigation"
          ${LBDEM} check ${CASES}/cavity.toml --set tracer.concentration=1)
bad_input(tracer_periodic_side "fixed_bed.toml: tracer.side: 'left': that axis is periodic"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set boundary.left.type=periodic
          --set boundary.right.type=periodic --set tracer.side=left)
bad_input(tracer_unresolved_at_check "column_tracer.toml: tracer.diffusivity: 1.5e-09 m\\^2/s is not resolved by this lattice: its grid Peclet number is at least 35.4"
          ${LBDEM} check ${CASES}/column_tracer.toml --set tracer.diffusivity=1.5e-9)
bad_input(tracer_front_in_2d "cavity.toml: tracer.side: \"front\" is a face normal to z, which a 2D case does not have"
          ${LBDEM} check ${CASES}/cavity.toml --set tracer.side=front)
bad_input(tracer_snapshots "cavity.toml: tracer.snapshots: -3: expected a number of concentration fields from 0"
          ${LBDEM} check ${CASES}/cavity.toml --set tracer.side=left --set tracer.snapshots=-3)
bad_input(cylinder_in_2d "fixed_bed.toml: domain.cylinder_diameter: is a 3D key .a column's wall along z."
          ${LBDEM} check ${CASES}/fixed_bed.toml --set domain.cylinder_diameter=0.01)
bad_input(cylinder_too_wide "pipe3d.toml: domain.cylinder_diameter: 0.03 m is wider than the box's section .0.022 m across."
          ${LBDEM} check ${CASES}/pipe3d.toml --set domain.cylinder_diameter=0.03)
bad_input(cylinder_too_narrow "pipe3d.toml: domain.cylinder_diameter: 0.003 m is under 4 nodes of dx = 0.001 m across"
          ${LBDEM} check ${CASES}/pipe3d.toml --set domain.cylinder_diameter=0.003)
bad_input(cylinder_negative "pipe3d.toml: domain.cylinder_diameter: -0.02 must be positive .in metres."
          ${LBDEM} check ${CASES}/pipe3d.toml --set domain.cylinder_diameter=-0.02)
bad_input(tracer_short_pulse "column.toml: tracer.pulse_duration: 0.0001 s is shorter than the tracer's time step"
          ${LBDEM} check ${CASES}/column.toml --set tracer.pulse_duration=1e-4 --set tracer.time_step=0.01
          --set tracer.diffusivity=5e-8)
bad_input(number_for_path "fixed_bed.toml: particles.file: expected the path of a particle file .CSV. .a non-empty string., got an integer 3"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=3)

# Unknown keys: the nearest known one suggested.
bad_input(unknown_section "cavity.toml: fluidd: unknown key. did you mean .fluid.\\?"
          ${LBDEM} check ${CASES}/cavity.toml --set fluidd.tau=0.8)
bad_input(derived_key "cavity.toml: domain.nx: unknown key. did you mean .domain.dx.\\?"
          ${LBDEM} check ${CASES}/cavity.toml --set domain.nx=-5)
bad_input(misspelt_nested_key "cavity.toml: boundary.top.velocty: unknown key. did you mean .boundary.top.velocity.\\?"
          ${LBDEM} check ${CASES}/cavity.toml --set "boundary.top.velocty=[0.01, 0]")
bad_input(set_empty_key "cavity.toml:  =1: --set expects section.key=value. the key is empty"
          ${LBDEM} check ${CASES}/cavity.toml --set " =1")
bad_input(set_empty_component "cavity.toml: domain.: --set has an empty key component"
          ${LBDEM} check ${CASES}/cavity.toml --set domain.=1)

# A TOML syntax error: the line, the column and the line as typed.
bad_input(syntax_error "syntax_error.toml: line 8, column 7: .*the line reads \"tau = = 0.8\""
          ${LBDEM} check ${BAD_INPUT}/syntax_error.toml)

# Values out of range: the key, the value and what is allowed.
bad_input(dx_zero "cavity.toml: domain.dx: 0 must be positive"
          ${LBDEM} check ${CASES}/cavity.toml --set domain.dx=0)
bad_input(width_negative "cavity.toml: domain.width: -5 must be positive"
          ${LBDEM} check ${CASES}/cavity.toml --set domain.width=-5)
bad_input(width_not_whole "cavity.toml: domain.width: 0.01005 m is not a whole number .at least 3. of domain.dx = 0.0001 m"
          ${LBDEM} check ${CASES}/cavity.toml --set domain.width=0.01005)
bad_input(rho_negative "cavity.toml: fluid.rho = -1 must be a positive number"
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.rho=-1)
bad_input(nu_zero "cavity.toml: fluid.nu = 0 must be a positive number"
          ${LBDEM} check ${CASES}/cavity.toml --set fluid.nu=0)
bad_input(tau_half "poiseuille.toml: fluid.tau = 0.5 must be greater than 0.5"
          ${LBDEM} check ${CASES}/poiseuille.toml --set fluid.tau=0.5)
bad_input(output_interval_negative "cavity.toml: output.interval: -1 must be positive"
          ${LBDEM} check ${CASES}/cavity.toml --set output.interval=-1)
bad_input(end_time_zero "cavity.toml: run.end_time: 0 must be positive"
          ${LBDEM} check ${CASES}/cavity.toml --set run.end_time=0)
bad_input(max_steps_zero "cavity.toml: run.max_steps: 0 must be positive"
          ${LBDEM} check ${CASES}/cavity.toml --set run.max_steps=0)
bad_input(grid_out_of_range "cavity.toml: parallel.grid: \\[99999999999, 1\\] is out of range"
          ${LBDEM} check ${CASES}/cavity.toml --set "parallel.grid=[99999999999, 1]")
bad_input(dem_dt_negative "settling_disk.toml: dem.dt: -1 must be positive"
          ${LBDEM} check ${CASES}/settling_disk.toml --set dem.dt=-1)
bad_input(threshold_range "column.toml: packing.threshold: 2 must lie in \\[0, 1\\]"
          ${LBDEM} check ${CASES}/column.toml --set packing.threshold=2)

# A lattice velocity above 0.3: from a wall, the initial velocity, the irrigation rate.
bad_input(wall_speed "cavity.toml: boundary.top.velocity: \\[100, 0\\] m/s is .* in lattice units, above the 0.3"
          ${LBDEM} check ${CASES}/cavity.toml --set "boundary.top.velocity=[100, 0]")
bad_input(initial_speed "cavity.toml: fluid.initial_velocity: \\[0, 50\\] m/s is .* in lattice units, above the 0.3"
          ${LBDEM} check ${CASES}/cavity.toml --set "fluid.initial_velocity=[0, 50]")
bad_input(irrigation_speed "fixed_bed.toml: irrigation.rate: 1000000 mL/s is a mean inflow of .* in lattice units, above the 0.3"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set irrigation.rate=1e6)

# Files that are missing, folders, or not what they should be.
bad_input(case_is_folder "bad_input: cannot open the case file: it is a directory"
          ${LBDEM} check ${BAD_INPUT})
bad_input(particles_is_folder "bad_input: cannot open the particle file: it is a directory"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT})
bad_input(particles_unknown_column "unknown_column.csv: line 1: unknown column \"z\" .allowed: id, x, y, r, vx, vy, omega."
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/unknown_column.csv)
bad_input(particles_duplicate_column "duplicate_column.csv: line 1: column \"x\" appears twice"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/duplicate_column.csv)
bad_input(particles_short_row "short_row.csv: line 2: 3 values, but the header has 4 columns"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/short_row.csv)
bad_input(particles_no_header "no_header.csv: no header line .id,x,y,r"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/no_header.csv)
bad_input(packing_deck_missing "column.toml: packing.deck: .*nope.lmp: cannot open the LIGGGHTS deck"
          ${LBDEM} check ${CASES}/column.toml --set packing.deck=${BAD_INPUT}/nope.lmp)

# Images: missing, unreadable, empty, or empty after thresholding.
bad_input(packing_image_missing "column.toml: packing.image: .*nope.png: no such file"
          ${LBDEM} check ${CASES}/column.toml --set packing.source=image packing.image=${BAD_INPUT}/nope.png packing.pixel_size=1e-4)
bad_input(packing_pixel_size_missing "column.toml: packing.pixel_size: an image packing needs the pixel size"
          ${LBDEM} check ${CASES}/column.toml --set packing.source=image packing.image=${CLI_DATA}/black.png)
# A clump in pieces: its two spheres 2 mm apart (tests/coupling/case/test_case_config.cpp checks
# the other clump refusals).
file(WRITE ${BAD_INPUT}/clump_in_pieces.csv
     "id,x,y,z,r,clump\n1,0.002,0.004,0.008,0.001,3\n2,0.006,0.004,0.008,0.001,3\n")
bad_input(clump_in_pieces "clump_in_pieces.csv: clump: clump 3 is in pieces: particle 2 touches none"
          ${LBDEM} check ${CASES}/fixed_bed3d.toml --set particles.file=${BAD_INPUT}/clump_in_pieces.csv)
# A bed of voxels (packing.source = "voxels"): 3D only, a stack (not a 2D image), no porosity to
# reach, no threshold for solid fractions, no DEM, no leach; the stack's own refusals
# (no solid, no pore, wider than the domain) are tests/cli/voxel_bed.py's.
bad_input(voxels_2d "column.toml: packing.source: \"voxels\": the solid of a 3D image stack, for a 3D case"
          ${LBDEM} check ${CASES}/column.toml --set packing.source=voxels)
bad_input(voxels_missing_stack "fixed_bed_voxels3d.toml: packing.image: .*nope.nii: no such file or folder"
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set packing.image=${BAD_INPUT}/nope.nii)
bad_input(voxels_flat_image "black.png: image: not an image stack lbdem reads"
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set packing.image=${CLI_DATA}/black.png)
bad_input(voxels_target_porosity "fixed_bed_voxels3d.toml: packing.target_porosity: a bed of voxels keeps the scan's porosity"
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set packing.target_porosity=0.4)
bad_input(voxels_threshold_of_fractions "fixed_bed_voxels3d.toml: packing.threshold: packing.levels = \"solid_fraction\" takes each grey level"
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set packing.levels=solid_fraction packing.threshold=0.5)
bad_input(voxels_levels "fixed_bed_voxels3d.toml: packing.levels: \"fraction\" is not one of \"threshold\", \"solid_fraction\""
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set packing.levels=fraction)
bad_input(voxels_dem "fixed_bed_voxels3d.toml: dem.deck: a bed of voxels is at rest"
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set dem.deck=../liggghts_inputs/pour_cylinder3d.lmp)
bad_input(voxels_leach "fixed_bed_voxels3d.toml: leach: a bed of voxels has no particles to hold the mineral"
          ${LBDEM} check ${CASES}/fixed_bed_voxels3d.toml --set leach.duration=10)
bad_input(image_missing "nope.png: image: cannot be read: no such file"
          ${LBDEM} image-packing ${BAD_INPUT}/nope.png --pixel-size 1e-4 --out ${BAD_INPUT}/nope.csv)
bad_input(image_unreadable "not_an_image.png: image: cannot be read as an image .PNG, TIFF or PGM expected"
          ${LBDEM} image-packing ${BAD_INPUT}/not_an_image.png --pixel-size 1e-4 --out ${BAD_INPUT}/not_an_image.csv)
bad_input(image_empty_file "empty.png: image: cannot be read: the file is empty"
          ${LBDEM} image-packing ${BAD_INPUT}/empty.png --pixel-size 1e-4 --out ${BAD_INPUT}/empty.csv)
bad_input(image_uniform "black.png: image: empty after thresholding: the image is uniform .grey level 0."
          ${LBDEM} image-packing ${CLI_DATA}/black.png --pixel-size 1e-4 --out ${BAD_INPUT}/black.csv)
bad_input(image_no_solid "black.png: image: empty after thresholding: no pixel is brighter than the threshold 0.5 .no solid."
          ${LBDEM} image-packing ${CLI_DATA}/black.png --pixel-size 1e-4 --threshold 0.5 --out ${BAD_INPUT}/black.csv)
bad_input(image_all_solid "white.png: image: empty after thresholding: every pixel is brighter than the threshold 0.5 .all solid, no pore."
          ${LBDEM} image-packing ${CLI_DATA}/white.png --pixel-size 1e-4 --threshold 0.5 --out ${BAD_INPUT}/white.csv)
bad_input(image_pixel_size_zero "black.png: pixel_size: the pixel size must be > 0 .m., got 0"
          ${LBDEM} image-packing ${CLI_DATA}/black.png --pixel-size 0 --out ${BAD_INPUT}/black.csv)
bad_input(stack_not_nifti "not_a_volume.nii: image: cannot be read as NIfTI: .*not recognized as a NIFTI file"
          ${LBDEM} image-packing ${BAD_INPUT}/not_a_volume.nii --out ${BAD_INPUT}/not_a_volume.csv)
bad_input(stack_not_dicom "not_dicom: image: no DICOM series in the folder"
          ${LBDEM} image-packing ${BAD_INPUT}/not_dicom --out ${BAD_INPUT}/not_dicom.csv)
bad_input(stack_no_slices "no_slices: image: no DICOM series and no PNG or TIFF slices in the folder"
          ${LBDEM} image-packing ${BAD_INPUT}/no_slices --out ${BAD_INPUT}/no_slices.csv)
bad_input(stack_3d_case_missing "column3d.toml: packing.image: .*nope: no such file or folder .the image stack"
          ${LBDEM} check ${CASES}/column3d.toml --set packing.source=image packing.image=${BAD_INPUT}/nope)
# A run with an image packing refuses an unreadable image before the first step (exit 2).
bad_input(run_image_unreadable "not_an_image.png: image: cannot be read as an image"
          ${LBDEM} run ${CASES}/column.toml --out ${SCRATCH}/image_unreadable --overwrite --quiet
          --set packing.source=image packing.image=${BAD_INPUT}/not_an_image.png packing.pixel_size=1e-4)

# Memory (issue 13): `check` validates without allocating the lattice and prints the run's memory
# estimate; check and run refuse a case whose estimate exceeds the memory available. A 10000 x
# 10000 lattice checked within 1 GB of address space: valid (exit 0) where the machine has the
# estimated 30 GB, else refused naming the estimate and the limit (exit 2); never a crash.
file(WRITE ${BAD_INPUT}/huge.toml
     "[domain]\ndx = 1e-5\nwidth = 0.1\nheight = 0.1\n\n[fluid]\nnu = 1e-6\ntau = 0.8\n")
file(WRITE ${BAD_INPUT}/check_huge.sh [=[
ulimit -v 1000000
out=$("$1" check "$2" 2>&1); s=$?
printf '%s\n' "$out"
if [ $s -eq 0 ]; then
  printf '%s\n' "$out" | grep -Eq '^memory: an estimated 15.3 GB' && echo "check_huge: ok (valid)"
elif [ $s -eq 2 ]; then
  printf '%s\n' "$out" | grep -Eq '^lbdem: error: .*huge.toml: domain.dx: 1e-05 m gives 10000 x 10000 nodes; the run needs an estimated 15.3 GB .* more than the .* of memory available' &&
    [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] && echo "check_huge: ok (refused)"
fi
]=])
lbdem_cli_test(input_check_huge_no_allocation 0 "check_huge: ok"
               bash ${BAD_INPUT}/check_huge.sh ${LBDEM} ${BAD_INPUT}/huge.toml)
# An allocation that fails anyway (here under a 1 GB address-space limit, which the estimate does
# not see) is one line and exit status 1, no C++ exception text.
file(WRITE ${BAD_INPUT}/large.toml
     "[domain]\ndx = 1e-5\nwidth = 0.05\nheight = 0.05\n\n[fluid]\nnu = 1e-6\ntau = 0.8\n")
file(WRITE ${BAD_INPUT}/out_of_memory.sh [=[
ulimit -v 1000000
out=$("$1" run "$2" --out "$3" --overwrite --quiet 2>&1); s=$?
printf '%s\n' "$out"
[ $s -eq 1 ] && [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] &&
  printf '%s\n' "$out" | grep -Eq '^lbdem: error: .*large.toml: cannot allocate the lattice of 5000 x 5000 nodes \(out of memory. memory: an estimated' &&
  echo "out_of_memory: ok"
]=])
lbdem_cli_test(input_run_out_of_memory 0 "out_of_memory: ok"
               bash ${BAD_INPUT}/out_of_memory.sh ${LBDEM} ${BAD_INPUT}/large.toml ${SCRATCH}/out_of_memory)
bad_input(memory_refused "cavity.toml: domain.dx: 2.5e-07 m gives 40000 x 40000 nodes. the run needs an estimated 243 GB .*more than the [0-9.]+ [GMk]B of memory available to the process .*. increase domain.dx .domain.dx = [0-9.e-]+ m would fit: [0-9]+ x [0-9]+ nodes, an estimated .*. the finest spacing that fits and divides the domain into whole nodes. or run on more nodes$"
          ${LBDEM} check ${CASES}/cavity.toml --set domain.dx=2.5e-7 fluid.dt=1e-9)
bad_input(run_memory_refused "cavity.toml: domain.dx: 2.5e-07 m gives 40000 x 40000 nodes. the run needs an estimated 243 GB"
          ${LBDEM} run ${CASES}/cavity.toml --out ${SCRATCH}/memory_refused --overwrite --quiet --set domain.dx=2.5e-7 fluid.dt=1e-9)

# Size caps on the readers (issue 13), checked while reading: /dev/zero never ends.
bad_input(case_size_cap "/dev/zero: the case file is larger than the 16 MiB a case file may have"
          ${LBDEM} check /dev/zero)
bad_input(particles_size_cap "/dev/zero: the particle file is larger than the 256 MiB a particle file may have"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=/dev/zero)

# Refusals that name the key to change, and warnings of what is unlikely to be meant (issue 13).
bad_input(tau_huge "poiseuille.toml: fluid.tau = 1e\\+300 gives dt = .* the conversion to lattice units under- or overflows. choose fluid.tau"
          ${LBDEM} check ${CASES}/poiseuille.toml --set fluid.tau=1e300)
lbdem_cli_test(input_tau_near_half 0 "warning: .*poiseuille.toml: fluid.tau = 0.5000000001 is within 0.01 of 1/2 .tau - 1/2 = 1e-10"
               ${LBDEM} check ${CASES}/poiseuille.toml --set fluid.tau=0.5000000001)
lbdem_cli_test(input_tau_printed_as_given 0 "^units: dx = 0.0001 m, dt = 3.33333e-13 s, tau = 0.5000000001, nu"
               ${LBDEM} check ${CASES}/poiseuille.toml --set fluid.tau=0.5000000001)
lbdem_cli_test(input_output_interval_below_dt 0 "warning: .*cavity.toml: output.interval = 0.0001 s is shorter than the time step dt = 0.001 s"
               ${LBDEM} check ${CASES}/cavity.toml --set output.interval=1e-4)
lbdem_cli_test(input_max_steps_beyond_end_time 0 "warning: .*cavity.toml: run.max_steps = 200000 is more than the 100000 steps of run.end_time = 100 s"
               ${LBDEM} check ${CASES}/cavity.toml --set run.max_steps=200000)
lbdem_cli_test(input_end_time_beyond_max_steps 0 "warning: .*cavity.toml: run.end_time = 100 s is 100000 steps of dt = 0.001 s, more than run.max_steps = 10: the run stops at t = 0.01 s"
               ${LBDEM} check ${CASES}/cavity.toml --set run.max_steps=10)

# Overlapping disks in a particle file (issue 13): refused beyond half the smaller radius without a
# DEM (naming the file and the two ids), warned about below it; a UTF-8 byte-order mark accepted.
file(WRITE ${BAD_INPUT}/coincident.csv "id,x,y,r\n1,0.01,0.01,0.002\n2,0.01,0.02,0.002\n3,0.01,0.02,0.002\n")
file(WRITE ${BAD_INPUT}/touching.csv "id,x,y,r\n1,0.01,0.015,0.002\n2,0.01,0.0185,0.002\n3,0.01,0.03,0.002\n")
bad_input(particles_coincident "coincident.csv: particles 2 and 3: the disks overlap by 2 of the smaller radius .1 pair.s. of disks overlap.. without a dem.deck nothing pushes them apart, and at most 0.5"
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/coincident.csv)
lbdem_cli_test(input_particles_overlap_warning 0 "warning: .*touching.csv: 1 pair.s. of disks overlap, the most by 0.25 of the smaller radius .particles 1 and 2."
               ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/touching.csv)
lbdem_cli_test(input_particles_bom 0 "fixed_bed.toml: valid"
               bash -c "printf '\\357\\273\\277id,x,y,r\\n1,0.01,0.02,0.002\\n' > ${BAD_INPUT}/bom.csv && ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${BAD_INPUT}/bom.csv")

# The speed estimate of a pressure-driven bed (issue 13) is taken from the bed (Kozeny-Carman):
# within a factor 3 of the maximum speed the fixed bed's run reaches (its summary.json).
file(WRITE ${BAD_INPUT}/speed_estimate.sh [=[
estimate=$("$1" check "$2" | sed -n 's/^estimates: speed \([^ ]*\) m\/s.*/\1/p')
python3 -c "import json, sys
run = json.load(open(sys.argv[1]))['max_speed_m_per_s']; est = float(sys.argv[2])
print(f'estimate {est:.4g} m/s, the run reached {run:.4g} m/s, ratio {est / run:.3g}')
print('speed_estimate: ok' if 1 / 3 < est / run < 3 else 'speed_estimate: off by more than 3')" "$3" "$estimate"
]=])
lbdem_cli_test(input_speed_estimate_of_a_bed 0 "speed_estimate: ok"
               bash ${BAD_INPUT}/speed_estimate.sh ${LBDEM} ${CASES}/fixed_bed.toml ${SCRATCH}/fixed_bed/summary.json)
set_tests_properties(cli.input_speed_estimate_of_a_bed PROPERTIES FIXTURES_REQUIRED fixed_bed_run)

# check --print (issue 13): each number as the shortest text that reads back to it, integers as
# integers, and the printed case is a valid case again.
file(WRITE ${BAD_INPUT}/print_column.sh [=[
"$1" check "$2" --print > "$3" || exit 1
grep -Eq '^dx = 0.0003$' "$3" && grep -Eq '^ *n_particles = 90$' "$3" &&
  ! grep -Eq '[0-9]\.[0-9]{15,}' "$3" && "$1" check "$3" > /dev/null && echo "print_column: ok"
]=])
lbdem_cli_test(input_print_shortest_numbers 0 "print_column: ok"
               bash ${BAD_INPUT}/print_column.sh ${LBDEM} ${CASES}/column.toml ${BAD_INPUT}/printed_column.toml)

# 3D cases (domain.dimension = 3): the dimension, the vectors' and the rank grid's lengths, the
# z sides, and what a 3D case does not take yet.
bad_input(dimension_4 "duct3d.toml: domain.dimension: 4: expected 2 .the D2Q9 section. or 3 .a D3Q19 box."
          ${LBDEM} check ${CASES}/duct3d.toml --set domain.dimension=4)
bad_input(depth_not_whole "duct3d.toml: domain.depth: 0.00501 m is not a whole number .at least 3. of domain.dx"
          ${LBDEM} check ${CASES}/duct3d.toml --set domain.depth=0.00501)
bad_input(vector_2_in_3d "duct3d.toml: fluid.body_acceleration: expected an array of 3 numbers, got an array \\[1, 0\\]"
          ${LBDEM} check ${CASES}/duct3d.toml --set "fluid.body_acceleration=[1, 0]")
bad_input(grid_2_in_3d "duct3d.toml: parallel.grid: expected an array of 3 integers, got an array \\[1, 2\\]"
          ${LBDEM} check ${CASES}/duct3d.toml --set "parallel.grid=[1, 2]")
bad_input(grid_partly_zero_3d "duct3d.toml: parallel.grid: \\[1, 0, 2\\]: expected \\[px, py, pz\\] with px, py, pz >= 1, or \\[0, 0, 0\\]"
          ${LBDEM} check ${CASES}/duct3d.toml --set "parallel.grid=[1, 0, 2]")
bad_input(front_wall_normal_speed "duct3d.toml: boundary.front.velocity: \\[0, 0, 0.001\\]: a wall moves along itself only: its normal velocity component .z. must be 0"
          ${LBDEM} check ${CASES}/duct3d.toml --set "boundary.front.velocity=[0, 0, 0.001]")
bad_input(back_periodic_alone "duct3d.toml: boundary.front.type: boundary.back is periodic, so boundary.front must be periodic too"
          ${LBDEM} check ${CASES}/duct3d.toml --set boundary.back.type=periodic)
bad_input(back_side_in_2d "cavity.toml: boundary.back: unknown key"
          ${LBDEM} check ${CASES}/cavity.toml --set boundary.back.type=wall)
bad_input(disk_file_in_3d "fixed_bed_particles.csv: line 3: the header must name the columns id, x, y, z, r .and optionally vx, vy, vz, omega_x, omega_y, omega_z, clump. in a 3D case. \"z\" is missing"
          ${LBDEM} check ${CASES}/duct3d.toml --set particles.file=${CASES}/fixed_bed_particles.csv)
bad_input(sphere_file_in_2d "fixed_bed3d_particles.csv: line 4: unknown column \"z\" .allowed: id, x, y, r, vx, vy, omega."
          ${LBDEM} check ${CASES}/fixed_bed.toml --set particles.file=${CASES}/fixed_bed3d_particles.csv)
bad_input(sphere_outside_3d "fixed_bed3d_particles.csv: particle 1: centre .0.005557, 0.006338, 0.005224. m lies outside the domain .0, 0.008. x .0, 0.008. x .0, 0.004. m"
          ${LBDEM} check ${CASES}/fixed_bed3d.toml --set domain.depth=0.004)
bad_input(sphere_under_two_cells "fixed_bed3d_particles.csv: particle .*: the fluid sees a sphere of diameter .* under 2 lattice cells"
          ${LBDEM} check ${CASES}/fixed_bed3d.toml --set domain.dx=0.001)
bad_input(disk_deck_in_3d "dem.deck: .*single_disk.lmp:.*dimension 2: the case is 3D"
          ${LBDEM} check ${CASES}/duct3d.toml --set dem.deck=${PROJECT_SOURCE_DIR}/liggghts_inputs/single_disk.lmp)
bad_input(slab_irrigation_in_3d "pipe3d.toml: irrigation.mapping: .slab. is the 2D model's"
          ${LBDEM} check ${CASES}/pipe3d.toml --set irrigation.rate=3e-3 --set irrigation.mapping=slab)
bad_input(velocity_irrigation_in_3d "pipe3d.toml: irrigation.inlet: .velocity.: a 3D case is irrigated through the pressure inlet for now"
          ${LBDEM} check ${CASES}/pipe3d.toml --set irrigation.rate=3e-3 --set irrigation.inlet=velocity)
bad_input(grid_too_fine_3d "duct3d.toml: parallel.grid: parallel.grid = \\[1, 1, 20\\] needs 20 ranks but 1 were started"
          ${LBDEM} check ${CASES}/duct3d.toml --set "parallel.grid=[1, 1, 20]")
# A case with a tracer test says so, with the grid Peclet number at the estimated speed.
lbdem_cli_test(input_tracer_described 0
               "tracer: a pulse of 1 for 2 s at the top side once the flow has ended, D = 5e-08 m.2/s, grid Peclet number about 1.06"
               ${LBDEM} check ${CASES}/column_tracer.toml)
# Refused once the flow has run (the tracer's time step follows from its pore speeds): a duration
# of more steps than a run can take.
bad_input(tracer_duration_too_long "pipe3d_tracer.toml: tracer.duration: 1e\\+300 s of tracer time in steps of .* more than the 1e11 a run can take"
          ${LBDEM} run ${CASES}/pipe3d_tracer.toml --out ${SCRATCH}/tracer_duration --overwrite --quiet
          --set run.end_time=1 tracer.duration=1e300 output.vtk=false output.hdf5=false)

# The leach ([leach], issue 38): the keys it needs, values outside their range, the mineral given
# two ways, a model the case cannot run, a diffusivity the lattice cannot resolve.
set(LEACH_KEYS --set leach.duration=2.592e6 --set leach.reagent_concentration=102
    --set leach.reagent_diffusivity=5e-8 --set leach.rate_constant=1e-5
    --set leach.shell_diffusivity=2e-11 --set leach.grade=0.01 --set leach.mineral_molar_mass=0.0635)
bad_input(leach_without_duration "column.toml: leach.duration: not given: the leach time in seconds"
          ${LBDEM} check ${CASES}/column.toml --set leach.reagent_concentration=102)
bad_input(leach_negative_rate "column.toml: leach.rate_constant: -1e-05 must be positive .m/s."
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.rate_constant=-1e-5)
bad_input(leach_zero_concentration "column.toml: leach.reagent_concentration: 0 must be positive"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.reagent_concentration=0)
bad_input(leach_zero_shell_diffusivity "column.toml: leach.shell_diffusivity: 0 must be positive"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.shell_diffusivity=0)
bad_input(leach_grade_above_one "column.toml: leach.grade: 1.5 must lie in .0, 1. .the mineral's mass fraction."
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.grade=1.5)
bad_input(leach_grade_zero "column.toml: leach.grade: 0 must lie in .0, 1.."
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.grade=0)
bad_input(leach_stoichiometry "column.toml: leach.stoichiometry: -2 must be positive"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.stoichiometry=-2)
bad_input(leach_mineral_twice "column.toml: leach.molar_density: 400 mol/m\\^3 given with leach.grade"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.molar_density=400)
bad_input(leach_conversion_step "column.toml: leach.conversion_step: 0.7 must lie in .0, 0.5."
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.conversion_step=0.7)
bad_input(leach_unresolved "column.toml: leach.reagent_diffusivity: 1.5e-09 m\\^2/s is not resolved by this lattice"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.reagent_diffusivity=1.5e-9)
bad_input(leach_product_unresolved "column.toml: leach.product_diffusivity: 7e-10 m\\^2/s is not resolved"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.product_diffusivity=7e-10)
bad_input(leach_without_particles "cavity.toml: leach: the case has no particles to leach"
          ${LBDEM} check ${CASES}/cavity.toml ${LEACH_KEYS})
bad_input(leach_shrinking_particle_without_dem "fixed_bed.toml: leach.model: \"shrinking_particle\": the particles shrink and the bed settles under gravity in the DEM, and this case has none"
          ${LBDEM} check ${CASES}/fixed_bed.toml ${LEACH_KEYS} --set leach.model=shrinking_particle)
bad_input(leach_shrinking_particle_coupled "column.toml: leach.model: \"shrinking_particle\" with dem.deck = \"[^\"]*single_disk.lmp\": the bed settles on the packing's LIGGGHTS"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.model=shrinking_particle dem.deck=../liggghts_inputs/single_disk.lmp)
bad_input(leach_settle_time "column.toml: leach.settle_time: 0 must be positive"
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.model=shrinking_particle leach.settle_time=0)
bad_input(leach_grade_spread_range "column.toml: leach.grade_spread: 3 must lie in .0, 2."
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.grade_spread=3)
bad_input(leach_grade_spread_rich "column_leach.toml: leach.grade_spread: 0.5: about a grade of 0.5, the richest particles .3 standard deviations of the spread's normal deviate. would have a grade of 1.851, above 1"
          ${LBDEM} check ${CASES}/column_leach.toml --set leach.grade=0.5 leach.grade_spread=0.5)
bad_input(leach_bad_model "column.toml: leach.model: \"shrinking\" is not one of \"shrinking_core\", \"shrinking_particle\""
          ${LBDEM} check ${CASES}/column.toml ${LEACH_KEYS} --set leach.model=shrinking)
# A rate constant the lattice cannot take: refused once the flow is known (the solute step follows
# from its pore speeds), before the leach steps, naming the key, the particle and its rate.
bad_input(leach_rate_too_fast "fixed_bed.toml: leach.rate_constant: 1 m/s: surfaceSinks: particle 0 takes up [0-9.]+ of a surface node's concentration per step, above the lattice's 1/2"
          ${LBDEM} run ${CASES}/fixed_bed.toml --out ${SCRATCH}/leach_rate_too_fast --overwrite --quiet
          --set leach.side=top leach.duration=2e6 leach.reagent_concentration=100
          leach.reagent_diffusivity=2e-8 leach.rate_constant=1 leach.shell_diffusivity=2e-11
          leach.molar_density=400 output.vtk=false output.hdf5=false)
