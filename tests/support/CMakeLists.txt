# scantwin_test_support: checks of a page rendered by headless Chromium (DOM figure census, PNG
# statistics of a screenshot). Test-only: not part of any shipped target.
add_library(scantwin_test_support STATIC render_check.cpp)
target_include_directories(scantwin_test_support PUBLIC ${PROJECT_SOURCE_DIR})
# libpng (Debian libpng-dev) only for png_stats(); without it png_stats() reports that it is unavailable
# (the Chromium test then fails with that message).
find_package(PNG QUIET)
if(PNG_FOUND)
  target_link_libraries(scantwin_test_support PRIVATE PNG::PNG)
  target_compile_definitions(scantwin_test_support PRIVATE SCANTWIN_REPORT_HAVE_PNG=1)
else()
  message(WARNING "libpng not found (apt-get install libpng-dev): report screenshot check unavailable")
endif()
