# HTN planner: lowering of the resolved model, BN-guided search, plan-graph construction.
file(GLOB COPLAN_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_planner STATIC ${COPLAN_PLANNER_SOURCES})
target_include_directories(coplan_planner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_planner PUBLIC coplan_compiler coplan_bn)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_planner)
