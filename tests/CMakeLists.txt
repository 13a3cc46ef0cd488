# Tests: CMocka executables registered with CTest, one folder per area, one file per module.
find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Independent double-precision reference models (Eigen), shared by the tests and the benchmarks.
add_library(hlad_reference INTERFACE)
target_include_directories(hlad_reference INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${HLAD_GENERATED_DIR})
target_link_libraries(hlad_reference INTERFACE Eigen3::Eigen)

# hlad_add_test(<name> SOURCES <files...> [LIBS <libs...>] [LABELS <labels...>] [TIMEOUT <s>])
function(hlad_add_test name)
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
