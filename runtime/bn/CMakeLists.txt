# Discrete Bayesian networks: model, exact inference, learning, BIF and model-file I/O.
file(GLOB COPLAN_BN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_bn STATIC ${COPLAN_BN_SOURCES})
target_include_directories(coplan_bn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_bn PUBLIC coplan_support nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_bn)
