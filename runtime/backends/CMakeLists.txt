# Execution backends behind the executor's Backend interface: scripted (fault scripts),
# process (an external program speaking newline-delimited JSON) and the terminal human.
file(GLOB COPLAN_BACKENDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_backends STATIC ${COPLAN_BACKENDS_SOURCES})
target_include_directories(coplan_backends PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_backends PUBLIC coplan_executor coplan_planner nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_backends)
