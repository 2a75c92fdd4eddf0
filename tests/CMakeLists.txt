include(GoogleTest)
get_property(libs GLOBAL PROPERTY COPLAN_LIBRARIES)

# Unit tests: one file per feature, tests/unit/gtest_<feature>.cpp, all in one binary.
file(GLOB COPLAN_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(coplan_unit_tests ${COPLAN_UNIT_TESTS})
target_link_libraries(coplan_unit_tests PRIVATE ${libs} GTest::gtest GTest::gtest_main Threads::Threads)
target_compile_definitions(coplan_unit_tests PRIVATE
  COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COPLAN_BINARY="$<TARGET_FILE:coplan>")
add_dependencies(coplan_unit_tests coplan)
gtest_discover_tests(coplan_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

foreach(sub golden scenario fuzz report)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# Editor packages: TextMate grammar tests (npm) and Vim/Neovim checks; exit 77 means skipped.
add_test(NAME editors.grammar COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editors/run-grammar-tests.sh)
set_tests_properties(editors.grammar PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS editors)
add_test(NAME editors.vim COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editors/run-vim-tests.sh $<TARGET_FILE:coplan>)
set_tests_properties(editors.vim PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS editors)

# Language server: delimited-mode transcripts, and Neovim as a real client (77 = skipped).
add_test(NAME lsp.transcripts COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/lsp/run-transcripts.sh $<TARGET_FILE:coplan> ${PROJECT_SOURCE_DIR})
set_tests_properties(lsp.transcripts PROPERTIES TIMEOUT 120 LABELS lsp)
add_test(NAME lsp.nvim COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/lsp/run-nvim-test.sh $<TARGET_FILE:coplan>)
set_tests_properties(lsp.nvim PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 LABELS "lsp;editors")

# The Debian package: `cpack -G DEB` into a scratch folder, its control fields and files, and
# the binary extracted from it run on a shipped domain (tests/package/run-deb-test.sh; 77 =
# skipped without cpack or dpkg). Not in sanitizer trees, which build only the test programs.
if(COPLAN_SANITIZE STREQUAL "")
  add_test(NAME package.deb COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/run-deb-test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package.deb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS package)
endif()

# End-to-end scenarios: the paper's four cases planned and run on the Baxter simulator through
# the CLI, as a user would (virtual clock, seeded), and checked from their traces
# (tests/scenario/scenario_test.cpp); ctest names them scenario.<Suite>.<Case>.
add_executable(coplan_scenario_tests ${CMAKE_CURRENT_SOURCE_DIR}/scenario/scenario_test.cpp)
target_link_libraries(coplan_scenario_tests PRIVATE ${libs} GTest::gtest GTest::gtest_main)
target_compile_definitions(coplan_scenario_tests PRIVATE
  COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COPLAN_BINARY="$<TARGET_FILE:coplan>")
add_dependencies(coplan_scenario_tests coplan)
gtest_discover_tests(coplan_scenario_tests TEST_PREFIX scenario. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS scenario)
