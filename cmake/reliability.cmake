# Owns: the ctest cases that run reliability scripts rather than gtest: the short whole-study kill test.
# Not here: the scripts (tests/ensemble/kill_study.sh; its long soak is run by hand, see its header).
add_test(NAME KillStudy.ThreeSigkillsOfTheProcessGroupChangeNothing
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/ensemble/kill_study.sh 3 $<TARGET_FILE:silodem>)
set_tests_properties(KillStudy.ThreeSigkillsOfTheProcessGroupChangeNothing PROPERTIES TIMEOUT 600)
add_test(NAME KillStudy.ThreeSigkillsOfAChainsStudyChangeNothing
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/ensemble/kill_study.sh 3 $<TARGET_FILE:silodem> 0 chains)
set_tests_properties(KillStudy.ThreeSigkillsOfAChainsStudyChangeNothing PROPERTIES TIMEOUT 600)
