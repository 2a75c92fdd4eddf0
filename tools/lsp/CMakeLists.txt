# The language server (`coplan lsp`): JSON-RPC transport, document store, analysis and the
# LSP features, as a library so that tests and benchmarks drive it in-process.
file(GLOB COPLAN_LSP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_lsp STATIC ${COPLAN_LSP_SOURCES})
target_link_libraries(coplan_lsp PUBLIC coplan_compiler nlohmann_json::nlohmann_json)
target_compile_definitions(coplan_lsp PRIVATE COPLAN_LSP_VERSION="${PROJECT_VERSION}")
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_lsp)
