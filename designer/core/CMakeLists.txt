# scantwin_design: the data-based peak-filter design (paper section 3). Pure: no middleware, no file opened.
scantwin_library(scantwin_design scantwin_twin scantwin_socp PkgConfig::FFTW3 Threads::Threads)  # Threads: design_axes (options.h parallel_axes)
