# The Python module's tests (pytest from Debian), one ctest: tests/python/test_*.py against the CLI,
# CVXOPT and h5py. By hand: PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
add_test(NAME python_scantwin
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
                 --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest)
set_tests_properties(python_scantwin PROPERTIES LABELS "python" TIMEOUT 900
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SCANTWIN_BUILD_DIR=${PROJECT_BINARY_DIR};SCANTWIN_DESIGNER_EXE=$<TARGET_FILE:designer>;SCANTWIN_STAGE_SIM_EXE=$<TARGET_FILE:stage_sim>;PYTHONDONTWRITEBYTECODE=1")

# `cmake --install` of the Python package into a temporary prefix, imported from there.
add_test(NAME python_install
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${PROJECT_BINARY_DIR} ${Python_EXECUTABLE}
                 ${SCANTWIN_PYTHON_INSTALL_DIR} ${SCANTWIN_TEST_DATA})
set_tests_properties(python_install PROPERTIES LABELS "python" TIMEOUT 120)
