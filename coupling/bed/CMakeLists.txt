# Disks from an image of a section (image_packing, image_reader, render_packing): OpenCV's core, imgproc and imgcodecs.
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

# Spheres from a 3D image stack (image_stack): ITK's readers of DICOM series (GDCM), NIfTI, TIFF and
# PNG. Only those IO modules are asked for, and ITK_USE_FILE is not included: its include paths and
# IO factories stay out of the other targets (image_stack.cpp names the readers it uses). ITKGDCM
# brings GDCM itself (its warnings are silenced). ITK's configuration looks for the serial HDF5 as
# well (CMake warns that it is not parallel): lbdem links none of it, and its own HDF5 stays the
# parallel one found above.
find_package(ITK 5.2 QUIET COMPONENTS ITKCommon ITKIOImageBase ITKGDCM ITKIOGDCM ITKIONIFTI ITKIOTIFF ITKIOPNG)
if(NOT ITK_FOUND)
  message(FATAL_ERROR "lbdem needs ITK 5.2's image readers for 3D image stacks: install "
                      "libinsighttoolkit5-dev")
endif()
message(STATUS "Found ITK ${ITK_VERSION} (IO: GDCM, NIFTI, TIFF, PNG)")
add_library(lbdem_itk INTERFACE)
target_include_directories(lbdem_itk SYSTEM INTERFACE ${ITK_INCLUDE_DIRS})
target_link_libraries(lbdem_itk INTERFACE ${ITK_LIBRARIES})

# The particle bed: particle files, porosity measures, disks from an image of a section, and the
# bed builder (pour, file, image, target porosity).
add_library(lbdem_bed
  bed_builder.cpp
  bed_checks.cpp
  ball_fit.cpp
  circle_fit.cpp
  image_packing.cpp
  image_reader.cpp
  image_stack.cpp
  stack_checks.cpp
  stack_packing.cpp
  voxel_bed.cpp
  voxel_maps.cpp
  packing.cpp
  particle_file.cpp
  radial_porosity.cpp
  render_packing.cpp
)
target_include_directories(lbdem_bed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lbdem_bed
  PUBLIC lbdem_dem lbdem_case lbdem_lbm lbdem_options
  PRIVATE fmt::fmt lbdem_opencv lbdem_itk Eigen3::Eigen OpenMP::OpenMP_CXX)

