# scantwin_report: self-contained HTML design report (inline SVG, no network), issue 5 section 3.
#   svg_plot.*        scales, ticks, decimation, plots (no dependency)
#   report.h          ReportInput, make_report_input (designer data), render/write, run_report_command (CLI11)
#   render_check.*    checks of a page rendered by headless Chromium (DOM figure census, PNG statistics)
file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_report STATIC ${REPORT_SOURCES})
target_include_directories(scantwin_report PUBLIC ${PROJECT_SOURCE_DIR})
find_package(PNG REQUIRED)
target_link_libraries(scantwin_report PUBLIC scantwin_designer scantwin_io PRIVATE CLI11::CLI11 PNG::PNG)
