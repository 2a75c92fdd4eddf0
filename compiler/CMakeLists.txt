# Front end and lowering: diagnostics, parser, AST, semantic analysis, formatter, lowering.
# support/ is a library of its own (coplan_support), which the runtime links too.
add_subdirectory(support)
file(GLOB_RECURSE COPLAN_COMPILER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER COPLAN_COMPILER_SOURCES EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/support/")
add_library(coplan_compiler STATIC ${COPLAN_COMPILER_SOURCES})
target_include_directories(coplan_compiler PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_compiler PUBLIC coplan_support coplan_grammar nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(coplan_compiler PUBLIC COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_compiler)

# Compile docs/errors/*.md into the binary for `coplan explain`.
file(GLOB COPLAN_ERROR_DOCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/errors/*.md)
set(COPLAN_ERROR_DOCS_INC ${CMAKE_CURRENT_BINARY_DIR}/generated/compiler/diagnostics/error_docs.inc)
add_custom_command(
  OUTPUT ${COPLAN_ERROR_DOCS_INC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${COPLAN_ERROR_DOCS_INC} -DDOCS_DIR=${PROJECT_SOURCE_DIR}/docs/errors
          -P ${CMAKE_CURRENT_SOURCE_DIR}/diagnostics/embed_docs.cmake
  DEPENDS ${COPLAN_ERROR_DOCS} ${CMAKE_CURRENT_SOURCE_DIR}/diagnostics/embed_docs.cmake
  COMMENT "Embedding docs/errors")
target_sources(coplan_compiler PRIVATE ${COPLAN_ERROR_DOCS_INC})
target_include_directories(coplan_compiler PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The HDDL reader is compiled on its own, outside the unity batches, so that adding it leaves
# the batches of the other sources (and what each batch happens to include) as they were.
file(GLOB COPLAN_HDDL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hddl/*.cpp)
set_source_files_properties(${COPLAN_HDDL_SOURCES} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
