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
# A run with an image packing refuses an unreadable image before the first step (exit 2).
bad_input(run_image_unreadable "not_an_image.png: image: cannot be read as an image"
          ${LBDEM} run ${CASES}/column.toml --out ${SCRATCH}/image_unreadable --overwrite --quiet
          --set packing.source=image packing.image=${BAD_INPUT}/not_an_image.png packing.pixel_size=1e-4)
