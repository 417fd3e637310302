# scantwin_launcher: `twin run` (starts stage_sim serve, designer serve and monitor as processes,
# supervises them, writes the run folder and its HTML page).
scantwin_library(scantwin_launcher scantwin_cli scantwin_monitor_node scantwin_report scantwin_design_io scantwin_scenario scantwin_mat scantwin_io nlohmann_json::nlohmann_json
                 Threads::Threads)
