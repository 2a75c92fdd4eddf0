# Runtime executor: the plan controller (dispatch, retries, late failures, replanning hook),
# event loop with real and virtual clocks, trace writer and the backend interface.
file(GLOB COPLAN_EXECUTOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_executor STATIC ${COPLAN_EXECUTOR_SOURCES})
target_include_directories(coplan_executor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_executor PUBLIC coplan_compiler coplan_bn nlohmann_json::nlohmann_json Threads::Threads)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_executor)
