# Third-party dependencies: all Debian 12 packages (see setup.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# SuiteSparse 5.12 (Debian) ships neither CMake config nor .pc files.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
set(_ss_libs cholmod amd camd colamd ccolamd suitesparseconfig)
set(SUITESPARSE_LIBRARIES "")
foreach(_lib IN LISTS _ss_libs)
  find_library(SUITESPARSE_${_lib}_LIBRARY NAMES ${_lib} REQUIRED)
  add_library(SuiteSparse::${_lib} UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::${_lib} PROPERTIES
    IMPORTED_LOCATION "${SUITESPARSE_${_lib}_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SUITESPARSE_INCLUDE_DIR}")
endforeach()
# CHOLMOD needs LAPACK/BLAS at link time on Debian through its own deps; link them explicitly.
find_package(LAPACK REQUIRED)
set_property(TARGET SuiteSparse::cholmod APPEND PROPERTY INTERFACE_LINK_LIBRARIES
  SuiteSparse::amd SuiteSparse::camd SuiteSparse::colamd SuiteSparse::ccolamd
  SuiteSparse::suitesparseconfig ${LAPACK_LIBRARIES})

if(SCANTWIN_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
endif()

find_package(GTest REQUIRED)

# The engineer's tools (options in the top-level CMakeLists.txt).
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)  # Debian libmatio-dev, built with HDF5 (MAT v7.3)
if(SCANTWIN_WITH_PYTHON)
  # Debian's interpreter (numpy, scipy, cvxopt are Debian packages), not whatever python3 is on PATH.
  if(NOT Python_EXECUTABLE)
    if(Python3_EXECUTABLE)
      set(Python_EXECUTABLE ${Python3_EXECUTABLE})
    else()
      set(Python_EXECUTABLE /usr/bin/python3)
    endif()
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()
if(SCANTWIN_WITH_DDS AND SCANTWIN_WITH_CYCLONEDDS AND SCANTWIN_WITH_PYTHON)  # only the interop test uses it
  find_package(CycloneDDS 0.10 CONFIG REQUIRED)  # Debian cyclonedds-dev; idlc from cyclonedds-tools
endif()
