# Runtime layers; each subfolder with a CMakeLists.txt is one static library that appends itself to the
# global COPLAN_LIBRARIES property (link order: later folders may depend on earlier ones).
foreach(part bn kinematics planner executor backends)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
