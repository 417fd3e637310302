# scantwin_io: strict readers/writers of the data files of docs/data-formats.md.
scantwin_library(scantwin_io scantwin_twin nlohmann_json::nlohmann_json yaml-cpp)
