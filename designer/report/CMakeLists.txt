# scantwin_report: the self-contained HTML design report (inline SVG, no network), used by `designer`
# and the run page of `twin run`.
scantwin_library(scantwin_report scantwin_design scantwin_design_io scantwin_io)
