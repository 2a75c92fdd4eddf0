# The Coplan grammar: PEGTL rules and their error messages (header-only).
add_library(coplan_grammar INTERFACE)
target_include_directories(coplan_grammar INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_grammar INTERFACE taocpp::pegtl)
