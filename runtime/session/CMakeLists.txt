# One run of a plan as `coplan run` and `coplan replay` perform it (configuration, backend
# registry, trace header) and the planner behind re-planning during a run.
file(GLOB COPLAN_SESSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_session STATIC ${COPLAN_SESSION_SOURCES})
target_include_directories(coplan_session PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_session PUBLIC coplan_backends coplan_executor coplan_planner coplan_bn
                                            nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_session)
