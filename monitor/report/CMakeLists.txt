# scantwin_report: self-contained HTML design report (inline SVG, no network), issue 5 section 3.
#   svg_plot.*        scales, ticks, decimation, plots (no dependency)
#   report.h          ReportInput, make_report_input (designer data), render/write, run_report_command (CLI11)
#   render_check.*    checks of a page rendered by headless Chromium (DOM figure census, PNG statistics)
file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_report STATIC ${REPORT_SOURCES})
target_include_directories(scantwin_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_report PUBLIC scantwin_designer scantwin_io PRIVATE CLI11::CLI11)
# libpng (Debian libpng-dev) only for png_stats() of the screenshot check; without it the library still
# builds and png_stats() reports that it is unavailable (the Chromium test then fails with that message).
find_package(PNG QUIET)
if(PNG_FOUND)
  target_link_libraries(scantwin_report PRIVATE PNG::PNG)
  target_compile_definitions(scantwin_report PRIVATE SCANTWIN_REPORT_HAVE_PNG=1)
else()
  message(WARNING "libpng not found (apt-get install libpng-dev): report screenshot check unavailable")
endif()
