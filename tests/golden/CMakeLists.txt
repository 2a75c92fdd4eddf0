# Golden tests: the cases are the files under parse/, check/ and format/, found at run time, so
# adding a case needs no rebuild.
get_property(libs GLOBAL PROPERTY COPLAN_LIBRARIES)
add_executable(coplan_golden_tests golden_main.cpp)
set_target_properties(coplan_golden_tests PROPERTIES UNITY_BUILD OFF)
target_link_libraries(coplan_golden_tests PRIVATE ${libs} GTest::gtest)
target_compile_definitions(coplan_golden_tests PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME golden COMMAND coplan_golden_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(golden PROPERTIES TIMEOUT 300)
