# tests/sdk: `facegraph check-plugin` against the example plugin and against
# plugins broken on purpose, and the out-of-tree plugin workflow end to end
# (install, build against the installed package, check, run in a graph).

# Test plugins: kept out of the runner's plugin dir and the installation.
set(FG_PLUGIN_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(FG_PLUGIN_NO_INSTALL ON)
set(fg_expect ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)

# variant | expected exit | regexes the report must contain
set(fg_tp_good                 0 "^PASS test.sum/1: ports\\(\\) for the defaults: 2 inputs, 2 outputs"
                                 "^PASS test.sum/1: runs with its 1 optional input"
                                 "^PASS test.sum/1: allocation failure injected"
                                 "0 failed, 0 warnings: OK$")
set(fg_tp_bad_id               1 "^FAIL nodes\\[0\\]: malformed node type id \"Test.Bad-Id\""
                                 "^FAIL .*: the runner refuses it: .*malformed node type id")
set(fg_tp_bad_version          1 "^FAIL .*fg_test_bad_version.so: malformed plugin version \"v1.0\"")
set(fg_tp_default_out_of_range 1 "^FAIL test.sum/1: param scale: default 5 lies outside \\[0, 1\\]")
set(fg_tp_unknown_port_type    1 "^FAIL test.sum/1: output port frames: unknown buffer type 42")
set(fg_tp_forgets_output       1 "^FAIL test.sum/1: process\\(\\) returned FG_OK but did not set output frames")
set(fg_tp_unreported_error     1 "^FAIL test.sum/1: process\\(\\) returned -1 without reporting an error through host->error")
set(fg_tp_crash                1 "^FAIL test.sum/1: (crashed with signal|exited with status).* during: process\\(\\) on generated inputs")
set(fg_tp_leak                 1 "^FAIL test.sum/1: after destroy\\(\\), 2 block\\(s\\) from host->alloc were never freed"
                                 "^FAIL test.sum/1: leaks host->alloc blocks after a failed allocation")
set(fg_tp_prints               0 "^WARN test.sum/1: process\\(\\) printed to stdout/stderr .*summing 2 tracks")
set(fg_tp_nondeterministic     1 "^FAIL test.sum/1: not deterministic")
set(fg_tp_ports_at_max         1 "^PASS test.sum/1: ports\\(\\) for inputs=1: 1 inputs"
                                 "^FAIL test.sum/1: input port in0 is declared twice")
set(fg_tp_process_at_max       1 "^PASS test.sum/1: ports\\(\\) for inputs=1: 1 inputs, 2 outputs. process\\(\\) on generated inputs set every output"
                                 "^FAIL test.sum/1: (crashed with signal|exited with status).* during: create\\(\\) and process\\(\\) for inputs=4")

set(fg_tp_start                0 "^PASS test.early/1: start\\(\\) then process\\(\\) gives the outputs of create\\(\\) and process\\(\\)"
                                 "^PASS test.early/1: destroy\\(\\) after start\\(\\) without process\\(\\) frees everything"
                                 "0 failed, 0 warnings: OK$")
set(fg_tp_start_leaks          1 "^FAIL test.early/1: after start\\(\\) without process\\(\\) and destroy\\(\\), 1 block\\(s\\) from host->alloc were never freed")

foreach(v good bad_id bad_version default_out_of_range unknown_port_type forgets_output unreported_error
          crash leak prints nondeterministic ports_at_max process_at_max start start_leaks)
  facegraph_add_plugin(fg_test_${v} SOURCES test_plugin.c)
  string(TOUPPER ${v} V)
  target_compile_definitions(fg_test_${v} PRIVATE TP_${V})
  list(GET fg_tp_${v} 0 code)
  list(SUBLIST fg_tp_${v} 1 -1 pats)
  add_test(NAME sdk.check_plugin.${v}
           COMMAND ${fg_expect} ${code} ${pats} -- $<TARGET_FILE:facegraph> check-plugin $<TARGET_FILE:fg_test_${v}>)
endforeach()
# The crash variant dies on purpose; under ASan it is ASan that reports it.
set_tests_properties(sdk.check_plugin.crash sdk.check_plugin.process_at_max
                     PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:handle_segv=1")

add_test(NAME sdk.check_plugin.example
         COMMAND ${fg_expect} 0 "^PASS example.gain/1: deterministic" "^PASS example.smooth/1: validate\\(\\) accepts"
                 "0 failed, 0 warnings: OK$"
                 -- $<TARGET_FILE:facegraph> check-plugin $<TARGET_FILE:example_plugin>)
add_test(NAME sdk.check_plugin.usage
         COMMAND ${fg_expect} 2 "^usage: facegraph check-plugin FILE.so" -- $<TARGET_FILE:facegraph> check-plugin)
add_test(NAME sdk.check_plugin.not_a_plugin
         COMMAND ${fg_expect} 1 "^FAIL .*: cannot load: " -- $<TARGET_FILE:facegraph> check-plugin ${CMAKE_CURRENT_SOURCE_DIR}/test_plugin.c)

# Every built-in plugin passes check-plugin (warnings allowed: e.g. a node
# with a required input file cannot be run on generated data).  Plugins
# whose nodes render or encode video take ~30 s per check (never two at
# once), and minutes under the sanitizers, whose build their own tests cover.
set(fg_check_plugin_slow fg_render fg_playback fg_export)
get_property(fg_builtin_plugins GLOBAL PROPERTY FG_BUILTIN_PLUGINS)
foreach(p ${fg_builtin_plugins})
  add_test(NAME sdk.check_plugin.builtin.${p}
           COMMAND ${fg_expect} 0 "0 failed, [0-9]+ warnings: OK$" -- $<TARGET_FILE:facegraph> check-plugin $<TARGET_FILE:${p}>)
  set_tests_properties(sdk.check_plugin.builtin.${p} PROPERTIES TIMEOUT 120)
  if(p IN_LIST fg_check_plugin_slow)
    set_tests_properties(sdk.check_plugin.builtin.${p} PROPERTIES LABELS no_sanitize RESOURCE_LOCK fg_check_plugin_slow)
  endif()
endforeach()

# The out-of-tree workflow: install this build to a temporary prefix, build
# sdk/example as its own CMake project (and with pkg-config), check it, and
# run a graph with it.  Slow-ish (a configure + two builds): ~10 s.
# test.source feeds the graph known numbers; it sits in a dir of its own so
# FACEGRAPH_PLUGIN_PATH does not pick up the broken plugins above.
facegraph_add_plugin(fg_test_source SOURCES test_source.c)
set_target_properties(fg_test_source PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/source-plugin)
add_test(NAME sdk.out_of_tree
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/oot ${CMAKE_C_COMPILER} ${CMAKE_CURRENT_BINARY_DIR}/source-plugin
                 ${CMAKE_CXX_COMPILER})
set_tests_properties(sdk.out_of_tree PROPERTIES TIMEOUT 120 RUN_SERIAL ON)

# A plugin built with the previous minor's header (tests/sdk/abi_1_2/include,
# the SDK of ABI 1.2 as released): this host loads, checks and runs it.
add_library(fg_old_minor MODULE abi_1_2/old_minor.c)
target_include_directories(fg_old_minor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/abi_1_2/include)
set_target_properties(fg_old_minor PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/old-minor-plugin)
add_test(NAME sdk.abi_old_minor.check
         COMMAND ${fg_expect} 0 "^PASS .*: exports facegraph_plugin_v1, ABI 1.2 \\(host 1.[3-9]" "0 failed, 0 warnings: OK$"
                 -- $<TARGET_FILE:facegraph> check-plugin $<TARGET_FILE:fg_old_minor>)
add_test(NAME sdk.abi_old_minor.run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/abi_1_2/check_run.sh $<TARGET_FILE:facegraph>
                 ${CMAKE_CURRENT_SOURCE_DIR}/abi_1_2/graph.json ${CMAKE_CURRENT_BINARY_DIR}/old-minor-work
                 ${CMAKE_CURRENT_BINARY_DIR}/old-minor-plugin:${CMAKE_CURRENT_BINARY_DIR}/source-plugin)
