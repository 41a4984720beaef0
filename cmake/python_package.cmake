# Owns: the ctest case of the pip-installable Python package (python/pyproject.toml): installed into a fresh
# venv, its console scripts draw a tiny study's figures. Not here: the script (tests/install/pip_venv.sh).
if(BUILD_TESTING)
  add_test(NAME PythonPackage.PipInstallIntoAVenvDrawsTheFigures
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/pip_venv.sh $<TARGET_FILE:silodem>
                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(PythonPackage.PipInstallIntoAVenvDrawsTheFigures PROPERTIES TIMEOUT 300)
endif()
