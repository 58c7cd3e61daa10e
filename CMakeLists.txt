cmake_minimum_required(VERSION 3.18)
project(radreg VERSION 0.1.0 LANGUAGES CXX)

# radreg: registration of mobile 3-D radars (range, azimuth, elevation offset
# biases and platform attitude biases). Builds against what Debian 12 ships:
# Ceres 2.1, Eigen 3.4, GeographicLib 2.1, gflags 2.2, glog 0.6.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RADREG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RADREG_BUILD_BENCHMARKS "Build the Google Benchmark programs in tools/bench" OFF)

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(FCCP_INCLUDE_DIR libfccp/csv.h REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of a Monte Carlo study's problem

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# The library: every .cc under src/ except the command-line front ends.
file(GLOB_RECURSE RADREG_SOURCES CONFIGURE_DEPENDS src/*.cc)
add_library(radreg_lib STATIC ${RADREG_SOURCES})
target_include_directories(radreg_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src
                           ${GeographicLib_INCLUDE_DIRS} ${FCCP_INCLUDE_DIR})
target_link_libraries(radreg_lib PUBLIC Ceres::ceres Eigen3::Eigen
                      ${GeographicLib_LIBRARIES} gflags glog::glog
                      nlohmann_json::nlohmann_json Threads::Threads OpenSSL::Crypto)
# No source path is compiled into the library: the program finds its
# scripts in its data directory (io/data_files.h), whose place relative to
# the executable's directory is fixed here (GNUInstallDirs: ../share/radreg).
include(GNUInstallDirs)
set(RADREG_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/radreg)
file(RELATIVE_PATH RADREG_BIN_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/radreg)
target_compile_definitions(radreg_lib PUBLIC RADREG_VERSION="${PROJECT_VERSION}"
                           PRIVATE RADREG_BIN_TO_DATA="${RADREG_BIN_TO_DATA}")

add_executable(radreg tools/radreg.cc)
target_link_libraries(radreg PRIVATE radreg_lib)

# The Python module (python/; README "From Python"): pybind11 against
# Debian's /usr/bin/python3 (not a pyenv/venv python3 on PATH).
option(RADREG_BUILD_PYTHON "Build the Python module radreg (pybind11, python/)" ON)
if(RADREG_BUILD_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  set_target_properties(radreg_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into a shared module
  pybind11_add_module(radreg_python python/radreg_module.cc)
  target_link_libraries(radreg_python PRIVATE radreg_lib)
  # radreg/_core.so beside the package's .py files in the build tree: the
  # tests put ${CMAKE_BINARY_DIR}/python on PYTHONPATH.
  set(RADREG_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python/radreg)
  set_target_properties(radreg_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${RADREG_PYTHON_BUILD_DIR})
  file(GLOB RADREG_PYTHON_FILES CONFIGURE_DEPENDS python/radreg/*.py)
  file(MAKE_DIRECTORY ${RADREG_PYTHON_BUILD_DIR})
  foreach(py ${RADREG_PYTHON_FILES})
    get_filename_component(py_name ${py} NAME)
    configure_file(${py} ${RADREG_PYTHON_BUILD_DIR}/${py_name} COPYONLY)
  endforeach()
  set(RADREG_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
      CACHE STRING "Where cmake --install puts the radreg package, under CMAKE_INSTALL_PREFIX (Debian: /usr/local/lib/python3.11/dist-packages is on /usr/bin/python3's path)")
  install(TARGETS radreg_python LIBRARY DESTINATION ${RADREG_PYTHON_INSTALL_DIR}/radreg)
  install(FILES ${RADREG_PYTHON_FILES} DESTINATION ${RADREG_PYTHON_INSTALL_DIR}/radreg)
endif()

# Installation (GNUInstallDirs; `cmake --install build [--prefix P]`, or the
# .deb below): the program in bin/, the scripts it runs and the problems in
# share/radreg/ (the data directory, io/data_files.h), the documentation in
# share/doc/radreg/ (README.md and BENCHMARKS.md, docs/ beside them so that
# their links hold). The scripts are also copied into share/radreg/ of the
# build tree, where the program in the build tree finds them.
set(RADREG_SCRIPTS tools/render_report.py tools/plot_montecarlo.py)
foreach(script ${RADREG_SCRIPTS})
  get_filename_component(script_name ${script} NAME)
  configure_file(${script} ${CMAKE_CURRENT_BINARY_DIR}/share/radreg/${script_name} COPYONLY)
endforeach()
install(TARGETS radreg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${RADREG_SCRIPTS} DESTINATION ${RADREG_DATA_INSTALL_DIR})
file(GLOB RADREG_PROBLEMS CONFIGURE_DEPENDS problems/*.json)
install(FILES ${RADREG_PROBLEMS} DESTINATION ${RADREG_DATA_INSTALL_DIR}/problems)
install(FILES README.md BENCHMARKS.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(GLOB RADREG_DOCS CONFIGURE_DEPENDS docs/*.md docs/*.png)
install(FILES ${RADREG_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# The Debian package: `cpack -G DEB --config build/CPackConfig.cmake` makes
# radreg_<version>_<arch>.deb (prefix /usr). Its Depends are the shared
# libraries the program and the Python module link (Ceres, glog, gflags,
# GeographicLib, OpenSSL, libstdc++ ...), found by dpkg-shlibdeps (dpkg-dev),
# plus python3 (the figure scripts; the module is built for this minor
# version); matplotlib (the HTML report, the Monte Carlo figures) is
# recommended, which apt installs by default. tools/package_check.sh checks
# it in CI.
# `install` (and so cpack) does not build `all` first, the tests included:
# what it installs is built by `cmake --build build --target radreg
# radreg_python` (or the full build).
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(CPACK_PACKAGE_NAME radreg)
set(CPACK_PACKAGE_VENDOR "radreg")
set(CPACK_PACKAGE_CONTACT "radreg maintainers <maintainers@users.noreply.radreg.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "registration (bias calibration) of mobile 3-D radars")
set(CPACK_PACKAGE_DESCRIPTION
    "radreg estimates the range, azimuth and elevation biases and the platform attitude biases of mobile 3-D radars from their plots of common targets, and simulates and studies such problems (Monte Carlo).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(RADREG_DEB_DEPENDS "python3")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
if(RADREG_BUILD_PYTHON)
  math(EXPR RADREG_PYTHON_NEXT_MINOR "${Python3_VERSION_MINOR} + 1")
  set(RADREG_DEB_DEPENDS "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}), python3 (<< ${Python3_VERSION_MAJOR}.${RADREG_PYTHON_NEXT_MINOR}), python3-numpy")
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, python3-pandas")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${RADREG_DEB_DEPENDS}")
include(CPack)

if(RADREG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE RADREG_TESTS CONFIGURE_DEPENDS tests/*_test.cc)
  foreach(test_source ${RADREG_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    add_executable(${test_name} ${test_source})
    target_link_libraries(${test_name} PRIVATE radreg_lib GTest::gtest GTest::gmock GTest::gtest_main)
    target_include_directories(${test_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    # The tests find their data in the source tree (RADREG_SOURCE_DIR); the
    # program and the library know no source path.
    target_compile_definitions(${test_name} PRIVATE
      RADREG_BINARY="$<TARGET_FILE:radreg>" RADREG_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    add_dependencies(${test_name} radreg)
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "GLOG_minloglevel=2")
  endforeach()
  # The README's commands, run (tests/docs/readme_test.py): every shell or
  # Python block of README.md is marked runnable (and run here) or not.
  find_program(RADREG_DOC_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT RADREG_DOC_PYTHON)
    find_program(RADREG_DOC_PYTHON NAMES python3 REQUIRED)
  endif()
  add_test(NAME readme_self_test COMMAND ${RADREG_DOC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/docs/readme_test.py --self-test)
  if(RADREG_BUILD_PYTHON)
    set(RADREG_README_PYTHON ${Python3_EXECUTABLE} ${CMAKE_BINARY_DIR}/python)
  endif()
  add_test(NAME readme_commands
           COMMAND ${RADREG_DOC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/docs/readme_test.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/README.md $<TARGET_FILE:radreg> ${RADREG_README_PYTHON})
  set_tests_properties(readme_commands PROPERTIES TIMEOUT 600)
  if(RADREG_BUILD_PYTHON)
    # pytest of the Python module (python/tests), with /usr/bin/python3.
    add_test(NAME python_module
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/tests)
    set_tests_properties(python_module PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RADREG_BINARY=$<TARGET_FILE:radreg>;RADREG_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};GLOG_minloglevel=2;MPLBACKEND=Agg"
      TIMEOUT 900)
  endif()
endif()

if(RADREG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB RADREG_BENCHES CONFIGURE_DEPENDS tools/bench/*_benchmark.cc)
  foreach(bench_source ${RADREG_BENCHES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    target_link_libraries(${bench_name} PRIVATE radreg_lib benchmark::benchmark)
    target_compile_definitions(${bench_name} PRIVATE RADREG_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()

# libFuzzer targets for the readers (tools/fuzz/*_fuzzer.cc; run them with
# tools/fuzz.sh). Needs clang: -DCMAKE_CXX_COMPILER=clang++-14. The readers'
# closure (src/io, src/data, src/geodesy) is built again as radreg_fuzz_lib with
# -fsanitize=address,undefined,fuzzer-no-link (src/recording too), the fuzzers with
# -fsanitize=fuzzer,address,undefined; undefined behaviour is fatal. The
# default (gcc) build is not affected.
option(RADREG_BUILD_FUZZERS "Build the libFuzzer targets in tools/fuzz (clang only)" OFF)
if(RADREG_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RADREG_BUILD_FUZZERS needs clang: -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(RADREG_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  file(GLOB RADREG_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS src/io/*.cc src/data/*.cc src/geodesy/*.cc
       src/recording/*.cc)
  add_library(radreg_fuzz_lib STATIC ${RADREG_FUZZ_LIB_SOURCES})
  target_include_directories(radreg_fuzz_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                             ${GeographicLib_INCLUDE_DIRS} ${FCCP_INCLUDE_DIR})
  target_link_libraries(radreg_fuzz_lib PUBLIC Ceres::ceres Eigen3::Eigen ${GeographicLib_LIBRARIES} glog::glog
                        nlohmann_json::nlohmann_json Threads::Threads)
  target_compile_options(radreg_fuzz_lib PRIVATE ${RADREG_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link)
  target_compile_definitions(radreg_fuzz_lib PRIVATE RADREG_BIN_TO_DATA="${RADREG_BIN_TO_DATA}")  # io/data_files.cc
  file(GLOB RADREG_FUZZERS CONFIGURE_DEPENDS tools/fuzz/*_fuzzer.cc)
  foreach(fuzzer_source ${RADREG_FUZZERS})
    get_filename_component(fuzzer_name ${fuzzer_source} NAME_WE)
    add_executable(${fuzzer_name} ${fuzzer_source})
    target_link_libraries(${fuzzer_name} PRIVATE radreg_fuzz_lib)
    target_compile_options(${fuzzer_name} PRIVATE ${RADREG_FUZZ_SANITIZERS} -fsanitize=fuzzer)
    target_link_options(${fuzzer_name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
