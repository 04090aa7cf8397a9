# The driver side: the case file, the run loop and the lbdem executable. Later: the DEM engine
# interface and its LIGGGHTS implementation (the only code that includes LIGGGHTS headers).
add_library(lbdem_coupling
  bench.cpp
  case_config.cpp
  packing.cpp
  particle_file.cpp
  prescribed_engine.cpp
  simulation.cpp
  sweep.cpp
)
target_include_directories(lbdem_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# `lbdem bench` finds the default column's packing and coupled case in the source tree.
set_source_files_properties(bench.cpp PROPERTIES COMPILE_DEFINITIONS LBDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(lbdem_coupling
  PUBLIC lbdem_lbm lbdem_options
  PRIVATE lbdem_io fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

add_executable(lbdem main.cpp)
target_link_libraries(lbdem PRIVATE lbdem_coupling CLI11::CLI11 fmt::fmt)
set_target_properties(lbdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The LIGGGHTS engine: LIGGGHTS' headers stay private to liggghts_engine.cpp.
target_sources(lbdem_coupling PRIVATE liggghts_engine.cpp)
target_link_libraries(lbdem_coupling PRIVATE LIGGGHTS::LIGGGHTS)

# Disks from an image of a section (image_packing.cpp): OpenCV's core, imgproc and imgcodecs.
# Debian's libopencv-{core,imgproc,imgcodecs}-dev ship neither OpenCVConfig.cmake nor a .pc file
# (those come with the whole libopencv-dev), so the headers and the three libraries are found
# directly. lbdem_opencv is usable by the tests too; OpenCV stays out of image_packing.h.
find_path(LBDEM_OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4)
find_library(LBDEM_OPENCV_CORE_LIBRARY opencv_core)
find_library(LBDEM_OPENCV_IMGPROC_LIBRARY opencv_imgproc)
find_library(LBDEM_OPENCV_IMGCODECS_LIBRARY opencv_imgcodecs)
if(NOT LBDEM_OPENCV_INCLUDE_DIR OR NOT LBDEM_OPENCV_CORE_LIBRARY OR NOT LBDEM_OPENCV_IMGPROC_LIBRARY
   OR NOT LBDEM_OPENCV_IMGCODECS_LIBRARY)
  message(FATAL_ERROR "lbdem needs OpenCV's core, imgproc and imgcodecs: install "
                      "libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev")
endif()
message(STATUS "Found OpenCV (core, imgproc, imgcodecs): ${LBDEM_OPENCV_INCLUDE_DIR}")
add_library(lbdem_opencv INTERFACE)
target_include_directories(lbdem_opencv SYSTEM INTERFACE ${LBDEM_OPENCV_INCLUDE_DIR})
target_link_libraries(lbdem_opencv INTERFACE ${LBDEM_OPENCV_IMGCODECS_LIBRARY} ${LBDEM_OPENCV_IMGPROC_LIBRARY}
                      ${LBDEM_OPENCV_CORE_LIBRARY})
target_sources(lbdem_coupling PRIVATE image_packing.cpp)
target_link_libraries(lbdem_coupling PRIVATE lbdem_opencv)
