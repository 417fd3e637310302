cmake_minimum_required(VERSION 3.20)
project(ScanTwin VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SCANTWIN_WITH_DDS "Build the Fast DDS processes (idl/, DDS adapters)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)

add_compile_options(-Wall -Wextra -Wpedantic)

enable_testing()

# Source folders, one CMake target each (see ARCHITECTURE.md).
add_subdirectory(twin)          # scantwin_twin: physics + shared numerics, no DDS, no file I/O
add_subdirectory(twin/io)       # scantwin_io: data-format files (CSV/JSON/YAML) of shared/spec/data-formats.md
add_subdirectory(designer/socp) # scantwin_socp: our interior-point SOCP solver on CHOLMOD
add_subdirectory(designer)      # scantwin_designer library + `designer` executable
add_subdirectory(stage_sim)     # `stage_sim` executable
add_subdirectory(monitor)
add_subdirectory(monitor/report)  # scantwin_report: HTML design report (inline SVG)
if(SCANTWIN_WITH_DDS)
  add_subdirectory(idl)
endif()
add_subdirectory(tests)
add_subdirectory(bench)
