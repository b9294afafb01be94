# The one test harness: fg_check.h's checks and the failure count they
# share.  Every C test links fg_test_support.
add_library(fg_test_support STATIC fg_check.c)
target_include_directories(fg_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fg_test_support PRIVATE m)
