# The fluid solver (D2Q9 and D3Q19 lattice Boltzmann) and the solute's advection-diffusion
# lattice (D2Q5, D3Q7); knows nothing of LIGGGHTS.
set(LBDEM_LBM_SOURCES
  units.cpp
  decomposition.cpp
  lattice.cpp
  boundary.cpp
  lattice_solver.cpp
  fluid_solver.cpp
  immersed_boundary.cpp
  solid_field.cpp
  sphere_overlap.cpp
  union_overlap.cpp
  advection_diffusion.cpp
  solute_lines.cpp
  solute_reactions.cpp
  transport_exchange.cpp
)
# lbdem_lbm_library(NAME [OPTIONS...]): the library from these sources; OPTIONS (interface
# targets) come after lbdem_options, so that their flags follow -march=native.
function(lbdem_lbm_library name)
  add_library(${name} ${LBDEM_LBM_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC lbdem_options ${ARGN} MPI::MPI_CXX OpenMP::OpenMP_CXX
                                       PRIVATE fmt::fmt)
endfunction()
lbdem_lbm_library(lbdem_lbm)

# The kernels have AVX-512 and AVX2 paths (line_kernel.h, immersed_boundary.cpp). Where the
# native build takes the AVX-512 one, the kernel tests also run on this copy of the library
# built without AVX-512 (tests/lbm/CMakeLists.txt), so that the AVX2 path is tested too.
if(LBDEM_BUILD_TESTS AND LBDEM_NATIVE_AVX512
   AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  add_library(lbdem_avx2_options INTERFACE)
  target_compile_options(lbdem_avx2_options INTERFACE -mno-avx512f)
  lbdem_lbm_library(lbdem_lbm_avx2 lbdem_avx2_options)
endif()

add_subdirectory(io)
