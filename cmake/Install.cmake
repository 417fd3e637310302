# `cmake --install` and the Debian package (docs/install.md).
#   bin/                         designer, stage_sim, monitor, twin          (CMAKE_INSTALL_BINDIR)
#   share/scantwin/              scantwin_dds_profiles.xml, scenarios/       (CMAKE_INSTALL_DATADIR)
#   share/man/man1/              one page per executable, made from its --help by help2man at build time
#   lib/python3.X/dist-packages/ scantwin (python/CMakeLists.txt)
# The executables find the profile and the scenarios next to themselves at run time (bin/../share/scantwin,
# idl/app/data_dirs.h) or through SCANTWIN_DDS_PROFILES / SCANTWIN_DATA_DIR: the tree can be moved.
# `cpack -G DEB` (in the build folder) makes scantwin_<version>_<arch>.deb with prefix /usr; its library
# dependencies come from dpkg-shlibdeps, the rest (Python packages, openssl) are listed below.
include(GNUInstallDirs)
# cpack and `make install` install what was built; they do not build the whole tree (tests included) first.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)

set(_exes designer stage_sim)
if(SCANTWIN_WITH_DDS)
  list(APPEND _exes monitor twin)
endif()
install(TARGETS ${_exes} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/idl/scantwin_dds_profiles.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/scantwin
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/scantwin/scenarios
        COMPONENT runtime FILES_MATCHING PATTERN "*.yaml" PATTERN "*.json")

# Man pages from --help (Debian help2man), gzipped as Debian wants them.
find_program(HELP2MAN help2man)
find_program(GZIP_EXE gzip)
if(HELP2MAN AND GZIP_EXE)
  set(_man_dir ${PROJECT_BINARY_DIR}/man)
  set(_what_designer "design a peak filter from a stage's frequency response and tracking errors")
  set(_what_stage_sim "the digital twin of a 6-DOF scan stage: export its data or serve it over DDS")
  set(_what_monitor "RMS tracking error per axis, region and scan over DDS, with a live page")
  set(_what_twin "run the distributed twin end to end, the scenario suite, the run's DDS-Security PKI")
  # twin's page documents `twin run` (the main job; `twin --help` lists only the subcommands)
  set(_help_twin "run --help")
  set(_pages)
  foreach(_e IN LISTS _exes)
    set(_page ${_man_dir}/${_e}.1.gz)
    set(_help --help)
    if(DEFINED _help_${_e})
      set(_help ${_help_${_e}})
    endif()
    add_custom_command(
      OUTPUT ${_page}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_man_dir}
      COMMAND ${HELP2MAN} --no-info --no-discard-stderr --section=1 "--help-option=${_help}" --source=ScanTwin
              --version-string=${PROJECT_VERSION} --name=${_what_${_e}} --output=${_man_dir}/${_e}.1 $<TARGET_FILE:${_e}>
      COMMAND ${GZIP_EXE} -n -9 -f ${_man_dir}/${_e}.1
      DEPENDS ${_e}
      COMMENT "man page ${_e}.1 (help2man)"
      VERBATIM)
    list(APPEND _pages ${_page})
  endforeach()
  add_custom_target(man_pages ALL DEPENDS ${_pages})
  install(FILES ${_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
else()
  message(WARNING "help2man or gzip not found (apt-get install help2man): no man pages installed")
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME scantwin)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "ScanTwin")
set(CPACK_PACKAGE_CONTACT "ScanTwin maintainers <scantwin@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "DDS digital twin of a 6-DOF scan stage and a data-based peak-filter designer")
set(CPACK_PACKAGE_DESCRIPTION
    "ScanTwin: a Fast DDS distributed digital twin of a high-precision scan stage (stage_sim, designer,
monitor, twin) and the data-based peak-filter design method, with the Python module scantwin.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Shared libraries (Fast DDS, fastcdr, FFTW, SuiteSparse, yaml-cpp, matio, cpp-httplib, libstdc++ ...): dpkg-shlibdeps.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# What dpkg-shlibdeps cannot see: the interpreter and Python packages of the module (the extension is
# built for this Python minor version), and the openssl program `twin run` makes the run's PKI with.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "openssl")
if(SCANTWIN_WITH_PYTHON)
  math(EXPR _py_next "${Python_VERSION_MINOR} + 1")
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS
         ", python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}), python3 (<< ${Python_VERSION_MAJOR}.${_py_next})"
         ", python3-numpy, python3-scipy, python3-h5py, python3-yaml")
endif()
set(CPACK_STRIP_FILES ON)
include(CPack)
