# One library per module so that a reader (and the linker) sees which module depends on which:
# core <- lbm, ib, dem <- coupling; lbm <- parallel (the lattice cut into blocks, one a process)
# <- coupling.
add_library(ibdem_core INTERFACE)
target_include_directories(ibdem_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ibdem_core INTERFACE Eigen3::Eigen OpenMP::OpenMP_CXX)

function(ibdem_module name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(_src)
    add_library(ibdem_${name} STATIC ${_src})
  else()
    add_library(ibdem_${name} INTERFACE)
  endif()
  get_target_property(_type ibdem_${name} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(ibdem_${name} INTERFACE ibdem_core ${ARGN})
  else()
    target_link_libraries(ibdem_${name} PUBLIC ibdem_core ${ARGN})
  endif()
endfunction()

ibdem_module(lbm)
ibdem_module(ib)
# errno is never read; without it std::sqrt needs no error branch, and the kernel weights of all
# markers are computed in vector registers (solver/ib/transfer.cpp, axis_weights).
set_source_files_properties(ib/transfer.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
ibdem_module(dem)
ibdem_module(parallel ibdem_lbm)
if(MPI_CXX_FOUND)
  target_link_libraries(ibdem_parallel PUBLIC MPI::MPI_CXX)
  target_compile_definitions(ibdem_parallel PUBLIC IBDEM_HAVE_MPI=1)
endif()
ibdem_module(coupling ibdem_lbm ibdem_ib ibdem_dem ibdem_parallel)
# The same for the cut cells' level set of the internal-fluid sums (coupling/internal_momentum.cpp).
set_source_files_properties(coupling/internal_momentum.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
