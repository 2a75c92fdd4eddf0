# Front end and lowering: diagnostics, parser, AST, semantic analysis, formatter, lowering.
file(GLOB_RECURSE COPLAN_COMPILER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_compiler STATIC ${COPLAN_COMPILER_SOURCES})
target_include_directories(coplan_compiler PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_compiler PUBLIC coplan_grammar nlohmann_json::nlohmann_json)
target_compile_definitions(coplan_compiler PUBLIC COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_compiler)
