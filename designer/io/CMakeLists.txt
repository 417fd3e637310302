# scantwin_design_io: the designer's files: design.yaml, CBF problems, filter.json of a design result.
scantwin_library(scantwin_design_io scantwin_design scantwin_io yaml-cpp nlohmann_json::nlohmann_json)
