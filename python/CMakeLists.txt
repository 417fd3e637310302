# The Python module `scantwin` (docs/python.md): python/scantwin/*.py over the extension
# scantwin._scantwin (pybind11). The build tree holds an importable package in build/python
# (PYTHONPATH=build/python); `cmake --install` puts it into Debian's dist-packages of the prefix.
pybind11_add_module(_scantwin MODULE NO_EXTRAS src/module.cpp)  # no LTO: the static libraries are not LTO objects
set_target_properties(_scantwin PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_include_directories(_scantwin PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_scantwin PRIVATE scantwin_design_io scantwin_scenario scantwin_mat scantwin_io scantwin_twin)
set(SCANTWIN_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/scantwin)
set_target_properties(_scantwin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SCANTWIN_PYTHON_PACKAGE_DIR})
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scantwin/*.py)
foreach(_f IN LISTS _py)
  get_filename_component(_n ${_f} NAME)
  configure_file(${_f} ${SCANTWIN_PYTHON_PACKAGE_DIR}/${_n} COPYONLY)
endforeach()
# Debian's layout: lib/python3.X/dist-packages under the prefix (/usr/local/lib/python3.11/dist-packages
# is on Debian's sys.path).
set(SCANTWIN_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/scantwin
    CACHE STRING "where `cmake --install` puts the Python package, relative to the prefix")
install(TARGETS _scantwin LIBRARY DESTINATION ${SCANTWIN_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES ${_py} DESTINATION ${SCANTWIN_PYTHON_INSTALL_DIR} COMPONENT python)
