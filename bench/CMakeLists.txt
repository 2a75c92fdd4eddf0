# Benchmarks: one binary per file bench/bench_<area>.cpp. Run them with `build/bench/bench_<area>`.
get_property(libs GLOBAL PROPERTY COPLAN_LIBRARIES)
file(GLOB COPLAN_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${COPLAN_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${libs} benchmark::benchmark Threads::Threads)
  target_compile_definitions(${name} PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
