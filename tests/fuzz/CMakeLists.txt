# Fuzz targets (tests/fuzz/README.md). With COPLAN_FUZZ=ON (clang; tools/fuzz configures it)
# each target links libFuzzer for coverage-guided runs. Otherwise each links the standalone
# driver, and the suite runs it on its corpus and regression files plus a fixed number of seeded
# mutations (ctest -L fuzz).
get_property(libs GLOBAL PROPERTY COPLAN_LIBRARIES)
set(COPLAN_FUZZ_MUTATIONS 5000 CACHE STRING "Seeded mutations per fuzz target in the test suite")

# coplan_fuzz_target(NAME DICT SEED-ARGS...): SEED-ARGS are the driver's inputs and --ext filters.
function(coplan_fuzz_target name dict)
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fail.cpp)
  if(NOT COPLAN_FUZZ)
    list(APPEND sources ${CMAKE_CURRENT_SOURCE_DIR}/driver.cpp)
  endif()
  add_executable(fuzz_${name} ${sources})
  set_target_properties(fuzz_${name} PROPERTIES UNITY_BUILD OFF)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${libs} Threads::Threads)
  if(COPLAN_FUZZ)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_test(NAME fuzz.${name}
             COMMAND fuzz_${name} --mutations ${COPLAN_FUZZ_MUTATIONS} --seed 1
                     --dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${dict}.dict ${ARGN}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  endif()
endfunction()

set(src ${PROJECT_SOURCE_DIR})
coplan_fuzz_target(task task --ext .task ${src}/domains ${src}/stdlib ${src}/tests/golden)
coplan_fuzz_target(bif bif --ext .bif ${src}/tests/data/bn ${CMAKE_CURRENT_SOURCE_DIR}/corpus/bif)
coplan_fuzz_target(plan_graph json --ext .json ${src}/tests/golden/compile)
coplan_fuzz_target(fault_script json --ext .json ${src}/domains/stool/faults ${src}/tests/scenario
                   ${src}/tests/data/executor)
coplan_fuzz_target(backend_message json --ext .jsonl ${CMAKE_CURRENT_SOURCE_DIR}/corpus/backend_message)
