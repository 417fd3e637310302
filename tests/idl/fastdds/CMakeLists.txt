# Fast DDS transport tests: real participants in real processes (the peer), each on a private domain
# id (dds_test_util.h), never at the same time as other DDS tests (LOCK).
add_executable(dds_test_peer peer/dds_test_peer.cpp)
# The hostile mode writes raw payloads through Fast DDS itself.
target_link_libraries(dds_test_peer PRIVATE scantwin_fastdds CLI11::CLI11 fastrtps fastcdr)
scantwin_test_folder(idl/fastdds LIBS scantwin_fastdds DEFS SCANTWIN_DDS_PEER="$<TARGET_FILE:dds_test_peer>"
                     DEPENDS dds_test_peer LOCK)
