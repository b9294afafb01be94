# fe_model: the editor's document model, plain C without SDL.
find_package(cJSON CONFIG REQUIRED)
find_package(Threads REQUIRED)
file(GLOB fe_model_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fe_model STATIC ${fe_model_sources})
target_include_directories(fe_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fe_model PUBLIC fg_framework fg_layout fg_curve cjson Threads::Threads m)
