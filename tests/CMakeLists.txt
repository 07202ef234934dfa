# Catch2 v2 suite: unit, consistency/convergence and physics regression tests, one executable,
# each TEST_CASE registered with CTest.
find_package(Catch2 2 REQUIRED)
# Eigen is the tests' independent oracle for the small dense solves of eqs. 5 and 7 (the engine's
# own are closed forms evaluated lane by lane in its SIMD passes).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(Catch)

file(GLOB IBSPH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(ibsph_tests main.cpp ${IBSPH_TEST_SOURCES})
target_include_directories(ibsph_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ibsph_tests PRIVATE ibsph_engine ibsph_warnings Catch2::Catch2 Eigen3::Eigen)
target_compile_definitions(ibsph_tests PRIVATE
  IBSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IBSPH_BINARY_DIR="${PROJECT_BINARY_DIR}"
  IBSPH_PYTHON="${IBSPH_PYTHON}"
  IBSPH_FALLING_CYLINDER="$<TARGET_FILE:falling_cylinder>"
  IBSPH_COUETTE_MIGRATION="$<TARGET_FILE:couette_migration>"
  IBSPH_RUNNER="$<TARGET_FILE:ibsph>")
# The analysis, regression, reliability and case-file tests drive the binaries.
add_dependencies(ibsph_tests falling_cylinder couette_migration ibsph)
# ctest -j2 runs two test processes on the 2-core machines: one OpenMP thread each, passive
# waiting, so that busy-waiting threads never fight over the cores (tests that compare thread
# counts set them explicitly).
# The sanitizer build looks for memory errors and undefined behaviour in the engine: it leaves out
# the physics runs tagged [long] (from 5 s of CPU in Release up: 50 to 100 times that under the
# sanitizers; the start-up flows and Taylor-Green, 4-5 minutes each there, the coupling run over
# the 900 s limit; their code paths are those of the short runs kept) and the tests tagged
# [scenario] that drive the scenario binaries as processes (exit codes, signals, resume, analysis
# scripts): each of their runs takes minutes under ASan + UBSan
# (the coarse 0.05 s falling cylinder: 10 CPU minutes) and they exercise the same engine code as
# the unit tests. A test spec that only excludes would select the hidden tests ([.flows-fine],
# the fine-resolution convergence runs): ~[.] keeps them out as in a plain run.
set(IBSPH_TEST_SPEC "")
if(IBSPH_SANITIZE)
  set(IBSPH_TEST_SPEC TEST_SPEC "~[long]~[scenario]~[.]")
endif()
catch_discover_tests(ibsph_tests ${IBSPH_TEST_SPEC} PROPERTIES TIMEOUT 900 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
add_test(NAME "test names: none holds a semicolon (ctest would cut it into entries that run nothing)"
         COMMAND ${CMAKE_COMMAND} -DTESTS=$<TARGET_FILE:ibsph_tests> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.cmake)
# Every relative link and heading anchor of the Markdown files, and every docs/ path named in the
# sources, resolves (scripts/check_doc_links.py; standard-library Python).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME "documents: every link, anchor and docs/ path in the tree resolves"
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py ${PROJECT_SOURCE_DIR})
endif()

# The engine as an installed package, used by a program outside the tree (tests/install_example).
# Not in the sanitizer build (the example is compiled without the sanitizers' runtime).
if(NOT IBSPH_SANITIZE)
  add_test(NAME "install: a program outside the tree builds with find_package(ibsph) and runs"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_example/run_install_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties("install: a program outside the tree builds with find_package(ibsph) and runs"
                       PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
