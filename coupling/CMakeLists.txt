# The driver side, one target per folder (each depends only on those listed before it):
#   case/  the typed case file, read and validated in one place
#   leach/ the leach's particle models: shrinking core, shrinking particle
#   dem/   the DEM engine interface, LIGGGHTS behind it, the prescribed bed, the factory
#   bed/   particle files, packings (pour, file, image) and their porosity
#   run/   the run: the coupling step, its observers, checkpoints, summary, the tracer test
#   app/   the lbdem executable and its commands (run, check, sweep, bench, image-packing)
add_subdirectory(case)
add_subdirectory(leach)
add_subdirectory(dem)
add_subdirectory(bed)
add_subdirectory(run)
add_subdirectory(app)
