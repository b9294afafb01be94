# The framework: a static library (graph loading, validation, plugin
# registry, host services, runtime with cache) that the runner (runner/)
# and the editor link.
find_package(cJSON CONFIG REQUIRED)
find_package(ZLIB REQUIRED) # crc32 of node cache files

add_library(fg_framework STATIC
  src/error.c src/json_pos.c src/registry.c src/plugin_index.c src/buffer.c src/host.c src/file_identity.c
  src/graph.c src/params.c src/validate.c src/hash.c src/runtime.c
  src/buffer_io.c src/node_cache.c src/fs.c src/output_clash.c src/crash_guard.c
  src/plugin_probe.c src/suggest.c src/desc_check.c src/node_ports.c src/shared_file.c)
target_include_directories(fg_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# fg_curve: the host's curve_eval service.
target_link_libraries(fg_framework PUBLIC facegraph::sdk fg_sys cjson ZLIB::ZLIB ${CMAKE_DL_LIBS} m PRIVATE fg_curve)
set(FG_INSTALL_PLUGIN_DIR ${CMAKE_INSTALL_PREFIX}/${FG_PLUGIN_SUBDIR})
target_compile_definitions(fg_framework PUBLIC
  FG_INSTALL_PLUGIN_DIR="${FG_INSTALL_PLUGIN_DIR}"
  FG_VERSION="${PROJECT_VERSION}")

# `facegraph batch`: SHA-256 of the row outputs from libgcrypt.
pkg_check_modules(LIBGCRYPT REQUIRED IMPORTED_TARGET libgcrypt)
add_library(fg_batch STATIC
  src/batch_manifest.c src/batch_row.c src/batch_record.c src/batch_run.c)
# libgcrypt is loaded once, on first use (pthread_once).
find_package(Threads REQUIRED)
# Its headers only: the library is loaded by a batch (batch_record.c).
# Its soname has been libgcrypt.so.20 since 1.6.
target_include_directories(fg_batch PRIVATE ${LIBGCRYPT_INCLUDE_DIRS})
target_compile_definitions(fg_batch PRIVATE FG_LIBGCRYPT_SONAME="libgcrypt.so.20")
target_link_libraries(fg_batch PUBLIC fg_framework ${CMAKE_DL_LIBS} Threads::Threads)
