# Baxter simulator: scene, world model, arm motion from IK and trajectories, grippers,
# perception, simulated human, fault injection, and the `sim` execution backend.
file(GLOB COPLAN_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_sim STATIC ${COPLAN_SIM_SOURCES})
target_include_directories(coplan_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_sim PUBLIC coplan_kinematics coplan_executor coplan_backends coplan_planner coplan_bn
                                        nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_sim)
