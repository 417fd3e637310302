# scantwin_mat: MAT v7.3 files (HDF5, read by MATLAB, h5py and Octave) of a run (run.mat, written by
# `twin run` from its report folder) and of a design (`designer design --mat`); docs/data-formats.md.
scantwin_library(scantwin_mat scantwin_io PkgConfig::MATIO nlohmann_json::nlohmann_json)
