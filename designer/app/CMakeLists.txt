# The `designer` executable: design / report / solve-cbf offline; serve / request over DDS.
# scantwin_designer_app holds the subcommands (tests call run_report_command in-process).
scantwin_library(scantwin_designer_app scantwin_designer_node scantwin_report scantwin_design_io scantwin_mat scantwin_app scantwin_cli)
if(SCANTWIN_WITH_DDS)
  target_link_libraries(scantwin_designer_app PUBLIC scantwin_fastdds)
endif()
scantwin_executable(designer designer SOURCES main.cpp LIBS scantwin_designer_app)
