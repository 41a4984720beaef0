# Owns: the generated docs' build target and drift tests: `cmake --build build --target docs` regenerates
# docs/HACKING.md's code map and recipe snippets and docs/MODEL.md's parameter table (docs/tools/*.py); the
# default suite's Docs.* tests fail when any of them has drifted (Docs.ProseNames: a file or name HACKING.md quotes
# is gone), and Docs.DriftIsCaught shows each check failing
# on a stale copy. Not here: the generators (docs/tools/), the prose around what they generate.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "docs: no python3, so no docs target and no Docs.* tests")
  return()
endif()
set(SILODEM_DOCS_TOOLS ${CMAKE_CURRENT_SOURCE_DIR}/docs/tools)
add_custom_target(docs
  COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/code_map.py --write
  COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/recipe_snippets.py --write
  COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/param_table.py --write --silodem $<TARGET_FILE:silodem>
  DEPENDS silodem WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} VERBATIM
  COMMENT "Regenerating docs/HACKING.md's code map and snippets, docs/MODEL.md's parameter table")
if(BUILD_TESTING)
  add_test(NAME Docs.CodeMap COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/code_map.py --check)
  add_test(NAME Docs.RecipeSnippets COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/recipe_snippets.py --check)
  add_test(NAME Docs.ParameterTable COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/param_table.py --check
    --silodem $<TARGET_FILE:silodem>)
  add_test(NAME Docs.ProseNames COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/prose_names.py --check)
  add_test(NAME Docs.DriftIsCaught COMMAND ${Python3_EXECUTABLE} ${SILODEM_DOCS_TOOLS}/test_docs_tools.py)
  set_tests_properties(Docs.DriftIsCaught PROPERTIES ENVIRONMENT "SILODEM_BINARY=$<TARGET_FILE:silodem>")
  set_tests_properties(Docs.CodeMap Docs.RecipeSnippets Docs.ParameterTable Docs.ProseNames Docs.DriftIsCaught
    PROPERTIES TIMEOUT 60)
endif()
