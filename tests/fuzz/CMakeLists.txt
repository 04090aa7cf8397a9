# Fuzz targets of the input readers (see docs/building.md#fuzzing): the case file (case_config), the
# particle file (particle_file) and the image of a section (image). Each target's
# LLVMFuzzerTestOneInput is built in two ways:
#  - LBDEM_FUZZ=ON (Clang): fuzz_TARGET, a libFuzzer binary with ASan and UBSan, on a copy of
#    the readers' sources (instrumented for coverage, toml++ compiled in); ctest label fuzz runs
#    each for LBDEM_FUZZ_SECONDS from the seeds of corpus/TARGET and regressions/TARGET.
#  - otherwise: fuzz_replay_TARGET (replay_main.cpp, no libFuzzer) on lbdem_coupling; ctest
#    label unit replays regressions/TARGET (the inputs that once revealed a bug) and the seeds.
set(FUZZ_TARGETS case_config particle_file image)
set(FUZZ_SRC ${CMAKE_CURRENT_SOURCE_DIR})

if(LBDEM_FUZZ)
  set(LBDEM_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs under ctest (label fuzz)")
  set(FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g
                 -fsanitize-ignorelist=${FUZZ_SRC}/ubsan_ignorelist.txt)

  # The readers, instrumented for libFuzzer's coverage (the rest of lbdem is not needed).
  set(C ${PROJECT_SOURCE_DIR}/coupling)
  add_library(lbdem_fuzz_readers STATIC
    ${C}/case/case_reader.cpp ${C}/case/case_validate.cpp ${C}/case/case_toml.cpp
    ${C}/case/case_validate_sides.cpp ${C}/case/case_validate_tracer.cpp
    ${C}/bed/particle_file.cpp ${C}/bed/image_packing.cpp ${C}/bed/image_reader.cpp
    ${C}/bed/circle_fit.cpp ${C}/bed/ball_fit.cpp ${C}/bed/render_packing.cpp
    ${PROJECT_SOURCE_DIR}/lbm/units.cpp ${PROJECT_SOURCE_DIR}/lbm/decomposition.cpp)
  target_include_directories(lbdem_fuzz_readers PUBLIC ${C}/case ${C}/bed ${C}/dem ${PROJECT_SOURCE_DIR}/lbm)
  # toml++ as headers (TOML_HEADER_ONLY=1), so that its parser is instrumented too.
  get_target_property(FUZZ_TOML_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(lbdem_fuzz_readers SYSTEM PRIVATE ${FUZZ_TOML_INCLUDE})
  target_compile_definitions(lbdem_fuzz_readers PRIVATE TOML_HEADER_ONLY=1)
  target_compile_features(lbdem_fuzz_readers PUBLIC cxx_std_17)
  target_compile_options(lbdem_fuzz_readers PRIVATE -fsanitize=fuzzer-no-link ${FUZZ_FLAGS})
  target_link_libraries(lbdem_fuzz_readers PUBLIC fmt::fmt lbdem_opencv MPI::MPI_CXX PRIVATE Eigen3::Eigen)

  add_custom_target(lbdem_fuzz_targets)
  foreach(t ${FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${FUZZ_FLAGS})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${FUZZ_FLAGS})
    target_link_libraries(fuzz_${t} PRIVATE lbdem_fuzz_readers lbdem_opencv)
    add_dependencies(lbdem_fuzz_targets fuzz_${t})
    # The first folder is libFuzzer's working corpus (new inputs go there), in the build tree;
    # the seeds and the regressions are read only. Crashers go to artifacts/TARGET/.
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${t})
    set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${t})
    file(MAKE_DIRECTORY ${work} ${artifacts})
    add_test(NAME fuzz.${t}
             COMMAND fuzz_${t} -max_total_time=${LBDEM_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10
                     -print_final_stats=1 -artifact_prefix=${artifacts}/
                     ${work} ${FUZZ_SRC}/corpus/${t} ${FUZZ_SRC}/regressions/${t})
    set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 0 RUN_SERIAL TRUE
                         ENVIRONMENT "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
    # The regressions and seeds once each through the instrumented target.
    add_test(NAME fuzz.${t}.regressions
             COMMAND fuzz_${t} -runs=0 ${FUZZ_SRC}/regressions/${t} ${FUZZ_SRC}/corpus/${t})
    set_tests_properties(fuzz.${t}.regressions PROPERTIES LABELS fuzz
                         ENVIRONMENT "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
  endforeach()
else()
  foreach(t ${FUZZ_TARGETS})
    add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${t} PRIVATE lbdem_coupling)
    if(t STREQUAL "image")
      target_link_libraries(fuzz_replay_${t} PRIVATE lbdem_opencv)
    endif()
    add_test(NAME fuzz.replay.${t}
             COMMAND fuzz_replay_${t} ${FUZZ_SRC}/regressions/${t} ${FUZZ_SRC}/corpus/${t})
    set_tests_properties(fuzz.replay.${t} PROPERTIES LABELS unit ENVIRONMENT "${LBDEM_MPI_ENV}")
  endforeach()
endif()
