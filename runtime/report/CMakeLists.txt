# Pictures of plans and runs (docs/report.md): plan graphs rendered with Graphviz's library
# (libgvc) and the self-contained HTML report of a run's trace.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBGVC IMPORTED_TARGET libgvc)
if(NOT LIBGVC_FOUND)
  message(FATAL_ERROR
    "Graphviz's library libgvc was not found (pkg-config libgvc): `coplan graph` and "
    "`coplan report` render plans with it. Install it with `apt-get install libgraphviz-dev` "
    "(tools/bootstrap.sh does), then configure again.")
endif()
file(GLOB COPLAN_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_report STATIC ${COPLAN_REPORT_SOURCES})
target_include_directories(coplan_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_report PUBLIC coplan_session coplan_executor coplan_compiler
                                           nlohmann_json::nlohmann_json PkgConfig::LIBGVC)
set_property(GLOBAL APPEND PROPERTY COPLAN_LIBRARIES coplan_report)
