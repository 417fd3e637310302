# Fast DDS tests (only with SCANTWIN_WITH_DDS=ON): real participants, real processes,
# each on a private domain id (tests/dds/dds_test_util.h), each with a ctest timeout.
add_executable(dds_test_peer peer/dds_test_peer.cpp)
target_link_libraries(dds_test_peer PRIVATE scantwin_idl CLI11::CLI11)

file(GLOB _dds_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_dds ${_dds_test_srcs})
target_link_libraries(test_dds PRIVATE scantwin_idl GTest::gtest GTest::gtest_main)
add_dependencies(test_dds dds_test_peer)
target_compile_definitions(test_dds PRIVATE
  SCANTWIN_TEST_DATA="${SCANTWIN_TEST_DATA}"
  SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SCANTWIN_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SCANTWIN_DDS_PEER="$<TARGET_FILE:dds_test_peer>")
gtest_discover_tests(test_dds DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "dds" TIMEOUT 120)
