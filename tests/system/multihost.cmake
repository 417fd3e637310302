# Several hosts (issue 22, item 2): tests/system/multihost_run.sh runs the default scenario with
# stage_sim, designer and monitor in their own network namespaces (root needed; skipped with the
# reason, exit 77, elsewhere). Included from tests/CMakeLists.txt.

# The multi-host profiles keep the topics' QoS of idl/scantwin_dds_profiles.xml and never multicast
# (quick, no DDS).
add_test(NAME dds_profiles_multihost_consistent
         COMMAND /usr/bin/python3 ${SCANTWIN_TESTS_DIR}/system/multihost_profiles_check.py ${PROJECT_SOURCE_DIR}/idl)
set_tests_properties(dds_profiles_multihost_consistent PROPERTIES LABELS "idl")

if(SCANTWIN_WITH_DDS)
  # discovery-server: two fast-discovery-server processes, the first killed mid-run, the monitor
  # started after the kill (insecure: Fast DDS 2.9 has no secure discovery server).
  # secure: DDS-Security on, SIMPLE discovery unicast to the listed hosts.
  foreach(_mode discovery-server secure)
    add_test(NAME multihost_${_mode}
             COMMAND bash ${SCANTWIN_TESTS_DIR}/system/multihost_run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${_mode})
    set_tests_properties(multihost_${_mode} PROPERTIES LABELS "system" TIMEOUT 180 SKIP_RETURN_CODE 77
                         RESOURCE_LOCK scantwin_dds_domains)
  endforeach()
endif()
