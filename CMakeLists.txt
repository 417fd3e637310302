cmake_minimum_required(VERSION 3.20)
project(ScanTwin VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# OFF: everything but the Fast DDS layer (idl/fastdds, the serve/request commands, the launcher,
# the regression suite and the monitor process) builds and is tested without Fast DDS installed.
option(SCANTWIN_WITH_DDS "Build the Fast DDS layer and the processes that use it" ON)
# The engineer's tools (docs/python.md, docs/matlab.md, docs/cyclonedds.md): the Python module, MAT
# files (libmatio, always: run.mat and designer --mat) and the Cyclone DDS interoperability test.
option(SCANTWIN_WITH_PYTHON "Build the Python module scantwin (pybind11, Debian's /usr/bin/python3)" ON)
option(SCANTWIN_WITH_CYCLONEDDS "Test that a Cyclone DDS C subscriber reads the topics of a run" ON)
# The Python module links the static libraries of every layer into one shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(ScanTwinTargets)

add_compile_options(-Wall -Wextra -Wpedantic)

# The fuzz tree (tests/fuzz/README.md): clang, every target instrumented with ASan + UBSan and
# libFuzzer's coverage; only the harnesses of tests/fuzz are meant to be built there.
option(SCANTWIN_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang only)" OFF)
if(SCANTWIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SCANTWIN_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -Wno-overloaded-virtual)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()

# One CMake target per layer; arrows point down only (ARCHITECTURE.md).
# 1. pure libraries: no middleware header, no file opened, no process state
add_subdirectory(twin)            # scantwin_twin      the twin's physics
add_subdirectory(designer/socp)   # scantwin_socp      our interior-point SOCP solver
add_subdirectory(designer/core)   # scantwin_design    the design method (paper section 3)
# 2. files, reports, scenarios
add_subdirectory(twin/io)         # scantwin_io        data files (docs/data-formats.md)
add_subdirectory(designer/io)     # scantwin_design_io design.yaml, CBF, filter.json of a design
add_subdirectory(designer/report) # scantwin_report    the HTML design report
add_subdirectory(stage_sim/scenario)  # scantwin_scenario  scenario YAML
add_subdirectory(twin/io/mat)     # scantwin_mat       MAT v7.3 files of a run and of a design (libmatio)
# 3. messages: typed bus, in-process fake; the Fast DDS implementation
add_subdirectory(idl)             # scantwin_msgs, scantwin_fastdds (idl/fastdds), scantwin_app (idl/app)
# 4. nodes (testable on the in-process bus)
add_subdirectory(stage_sim/node)  # scantwin_twin_node
add_subdirectory(designer/node)   # scantwin_designer_node
add_subdirectory(monitor/node)    # scantwin_monitor_node
# 5. apps
add_subdirectory(designer/app)    # designer
add_subdirectory(stage_sim/app)   # stage_sim
if(SCANTWIN_WITH_DDS)
  add_subdirectory(monitor/launcher)  # scantwin_launcher  `twin run`
  add_subdirectory(monitor/regress)   # scantwin_regress   `twin regress`
  add_subdirectory(monitor/app)       # monitor, twin
endif()
if(SCANTWIN_WITH_PYTHON)
  add_subdirectory(python)        # the Python module scantwin (layer 2's readers, the design, the solver)
endif()
add_subdirectory(tests)
add_subdirectory(bench)
# cmake --install and cpack -G DEB: executables, DDS profile, scenarios, man pages (docs/install.md)
include(Install)
if(SCANTWIN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
