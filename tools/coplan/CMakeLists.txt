# The `coplan` executable: one file per subcommand (cmd_*.cpp), each registering itself.
file(GLOB COPLAN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(coplan ${COPLAN_CLI_SOURCES})
set_target_properties(coplan PROPERTIES UNITY_BUILD OFF)
get_property(libs GLOBAL PROPERTY COPLAN_LIBRARIES)
target_link_libraries(coplan PRIVATE ${libs} Threads::Threads)
