# scantwin_monitor_node: the monitor node (RMS per axis/region/scan, before/after, the report folder).
scantwin_library(scantwin_monitor_node scantwin_msgs scantwin_io nlohmann_json::nlohmann_json)
