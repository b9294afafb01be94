# fe_eval: evaluating the edited graph on a worker thread (no SDL).
find_package(Threads REQUIRED)
file(GLOB fe_eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fe_eval STATIC ${fe_eval_sources})
target_include_directories(fe_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fe_eval PUBLIC fe_model fg_framework fg_raster Threads::Threads m)
