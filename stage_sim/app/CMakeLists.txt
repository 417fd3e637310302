# The `stage_sim` executable: export (offline files) and serve (the twin over DDS).
scantwin_library(scantwin_stage_sim_app scantwin_twin_node scantwin_scenario scantwin_io scantwin_app scantwin_cli)
if(SCANTWIN_WITH_DDS)
  target_link_libraries(scantwin_stage_sim_app PUBLIC scantwin_fastdds)
endif()
scantwin_executable(stage_sim stage_sim SOURCES main.cpp LIBS scantwin_stage_sim_app)
