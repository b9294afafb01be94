# schema.graphs: every graph under graphs/ (runnable examples only) and the
# samples in good/ validate against graphs/facegraph.schema.json;
# every sample in bad/ is rejected at the expected place; the graphs shown in
# docs/*.md (```json blocks with a "facegraph" key) validate too.
# Needs a python3 with jsonschema (Debian: python3-jsonschema, installed by
# scripts/install-deps.sh); prefer the system one, which apt provides.
set(fg_schema_python "")
find_program(FG_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(FG_PATH_PYTHON3 python3)
foreach(py ${FG_SYSTEM_PYTHON3} ${FG_PATH_PYTHON3})
  execute_process(COMMAND ${py} -c "import jsonschema"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(fg_schema_python ${py})
    break()
  endif()
endforeach()
if(NOT fg_schema_python)
  # Fail loudly at test time rather than skipping: the schema must be checked.
  set(fg_schema_python /usr/bin/python3)
  message(WARNING "tests/schema: no python3 with jsonschema; run scripts/install-deps.sh")
endif()
add_test(NAME schema.graphs
  COMMAND ${fg_schema_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_graphs.py
          ${PROJECT_SOURCE_DIR}/graphs/facegraph.schema.json
          ${PROJECT_SOURCE_DIR}/graphs
          ${CMAKE_CURRENT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/docs)
