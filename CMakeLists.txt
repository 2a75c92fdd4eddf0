cmake_minimum_required(VERSION 3.20)
project(coplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(COPLAN_UNITY "Unity build (faster full builds)" ON)
set(COPLAN_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address' (ASan+UBSan) or 'thread' (TSan)")
option(COPLAN_BENCH "Build benchmarks" ON)
option(COPLAN_TESTS "Build tests" ON)
option(COPLAN_FUZZ "Build the fuzz targets with libFuzzer (clang; see tools/fuzz)" OFF)

set(CMAKE_UNITY_BUILD ${COPLAN_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16)

add_compile_options(-Wall -Wextra -Wpedantic)
if(COPLAN_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(COPLAN_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT COPLAN_SANITIZE STREQUAL "")
  message(FATAL_ERROR "COPLAN_SANITIZE must be empty, 'address' or 'thread'")
endif()

find_package(pegtl 3.2 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# The pipeline, in order: grammar -> compiler -> runtime -> command-line tool.
add_subdirectory(grammar)
add_subdirectory(compiler)
add_subdirectory(runtime)
file(GLOB COPLAN_LSP_SOURCES ${PROJECT_SOURCE_DIR}/tools/lsp/*.cpp)
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/lsp/CMakeLists.txt AND COPLAN_LSP_SOURCES)
  add_subdirectory(tools/lsp)
endif()
add_subdirectory(tools/coplan)

if(COPLAN_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(COPLAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(COPLAN_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()

# Installation (docs/install.md): `cmake --install build --prefix P` puts coplan in P/bin, the
# standard library, where the installed binary looks for it, in P/share/coplan/stdlib, the
# example domains in P/share/coplan/domains, and the docs (which `explain` and SARIF's helpUri
# name) in P/share/doc/coplan; tools/coplan adds the man pages and shell completions.
include(GNUInstallDirs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/stdlib/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/stdlib)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/domains/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coplan/domains)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package of the same files: `cd build && cpack -G DEB`.
set(CPACK_PACKAGE_NAME coplan)
set(CPACK_PACKAGE_VENDOR "Coplan")
set(CPACK_PACKAGE_CONTACT "Coplan maintainers <coplan@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Plan and run human-robot collaborative assembly")
# The long description's lines are kept under 80 columns, as dpkg shows them.
set(CPACK_PACKAGE_DESCRIPTION
    "Coplan is a task language for human-robot collaborative assembly with its
linter, formatter and language server, an HTN planner guided by Bayesian
networks, and a concurrent executor with a Baxter simulator.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION devel)
# Depends is computed by dpkg-shlibdeps from the libraries the binary links.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
# Man pages are compressed in the staged tree (cmake/package_man_pages.cmake).
set(CPACK_PRE_BUILD_SCRIPTS ${PROJECT_SOURCE_DIR}/cmake/package_man_pages.cmake)
include(CPack)
