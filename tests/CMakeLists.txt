# Tests: CMocka executables registered with CTest, one folder per area, one file per module.
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Independent double-precision reference models (Eigen), shared by the tests and the benchmarks.
add_library(hlad_reference INTERFACE)
target_include_directories(hlad_reference INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${HLAD_GENERATED_DIR})
target_link_libraries(hlad_reference INTERFACE Eigen3::Eigen)

# An unoptimised build (-O0, and --coverage on top) runs the closed-loop sweeps several times
# slower; its time-outs scale so that they still catch a hang, not the build type.
if(CMAKE_BUILD_TYPE STREQUAL "Debug" OR HLAD_COVERAGE)
  set(HLAD_TEST_TIMEOUT_SCALE_DEFAULT 4)
else()
  set(HLAD_TEST_TIMEOUT_SCALE_DEFAULT 1)
endif()
set(HLAD_TEST_TIMEOUT_SCALE ${HLAD_TEST_TIMEOUT_SCALE_DEFAULT} CACHE STRING "factor on every test's time-out")

# Runs at the end of an area's CMakeLists.txt (deferred by hlad_add_test), where its tests'
# properties, including time-outs set after hlad_add_test, can still be changed.
function(hlad_scale_timeouts)
  get_property(area_tests DIRECTORY PROPERTY TESTS)
  foreach(t ${area_tests})
    get_test_property(${t} TIMEOUT t_timeout)
    if(t_timeout)
      math(EXPR t_timeout "${t_timeout} * ${HLAD_TEST_TIMEOUT_SCALE}")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${t_timeout})
    endif()
  endforeach()
endfunction()

# hlad_add_test(<name> SOURCES <files...> [LIBS <libs...>] [LABELS <labels...>] [TIMEOUT <s>])
function(hlad_add_test name)
  get_property(scaled DIRECTORY PROPERTY HLAD_TIMEOUTS_SCALED)
  if(NOT scaled AND NOT HLAD_TEST_TIMEOUT_SCALE EQUAL 1)
    set_property(DIRECTORY PROPERTY HLAD_TIMEOUTS_SCALED TRUE)
    cmake_language(DEFER CALL hlad_scale_timeouts)
  endif()
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE ${CMOCKA_LIBRARY} hlad_reference ${T_LIBS})
  hlad_host_target(${name})
  add_dependencies(${name} hlad_params_header)  # every test may include hlad/params.hpp
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "unit;${T_LABELS}"
                       ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=STDOUT")
endfunction()

file(GLOB HLAD_TEST_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT HLAD_TEST_AREAS)
foreach(area_file ${HLAD_TEST_AREAS})
  get_filename_component(area_dir ${area_file} DIRECTORY)
  add_subdirectory(${area_dir})
endforeach()
