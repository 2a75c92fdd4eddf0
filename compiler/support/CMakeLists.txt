# Small helpers every layer may use (the compiler, the runtime and the tools): work split over
# threads, and whole-file input and the one atomic writer (file_io.hpp). Depends on nothing of
# the project.
file(GLOB COPLAN_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(coplan_support STATIC ${COPLAN_SUPPORT_SOURCES})
target_include_directories(coplan_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coplan_support PUBLIC Threads::Threads)
