# Runtime layers; each subfolder with a CMakeLists.txt and sources is one static library that
# appends itself to the global COPLAN_LIBRARIES property (link order: later folders may depend on
# earlier ones).
foreach(part bn kinematics planner executor backends sim session report)
  file(GLOB_RECURSE part_sources ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND part_sources)
    add_subdirectory(${part})
  endif()
endforeach()
