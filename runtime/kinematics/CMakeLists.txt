# Kinematics: URDF loading, kinematic chains, forward/inverse kinematics and joint-space motion timing.
find_package(tinyxml2 REQUIRED)
get_filename_component(COPLAN_KINEMATICS_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
file(GLOB COPLAN_KINEMATICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_kinematics STATIC ${COPLAN_KINEMATICS_SOURCES})
target_include_directories(coplan_kinematics PUBLIC ${COPLAN_KINEMATICS_ROOT})
target_link_libraries(coplan_kinematics PUBLIC Eigen3::Eigen PRIVATE tinyxml2::tinyxml2)
target_compile_definitions(coplan_kinematics PRIVATE COPLAN_KINEMATICS_SOURCE_DIR="${COPLAN_KINEMATICS_ROOT}")
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_kinematics)
