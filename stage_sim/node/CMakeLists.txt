# scantwin_twin_node: the twin node (scan loop, its own check of received filters) on the bus interface.
scantwin_library(scantwin_twin_node scantwin_twin scantwin_msgs nlohmann_json::nlohmann_json)
