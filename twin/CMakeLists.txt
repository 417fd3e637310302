# scantwin_twin: the twin's physics and shared numerics. Pure: no middleware, no file opened.
scantwin_library(scantwin_twin Eigen3::Eigen PkgConfig::FFTW3)
