# Fuzz harnesses (tests/fuzz/fuzz_*.cpp, one per target) and their seed corpora
# (tests/fuzz/corpus/<target>/; the DBC seeds are made by the build, below).
#  - every build: hlad-fuzz-<t>-replay runs the harness on its checked-in corpus (CTest
#    fuzz_replay_<t>), so the invariants are exercised by gcc, ASan and UBSan builds too;
#  - -DHLAD_FUZZ=ON with clang: the libFuzzer executables hlad-fuzz-<t>, with the libraries they
#    reach built with coverage (fuzzer-no-link) + ASan + UBSan. `make fuzz` / `make fuzz-short`
#    run them (tools/fuzz.sh); hlad-fuzz-dbc (can_dbc/module.cmake) is the fourth target.
set(hlad_fuzz_targets ecu codec cli)
set(hlad_fuzz_libs_ecu hlad_firmware hlad_hal_loopback)
set(hlad_fuzz_libs_codec hlad_can_codec)
set(hlad_fuzz_libs_cli hlad_sim_args)

foreach(t ${hlad_fuzz_targets})
  add_executable(hlad-fuzz-${t}-replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_include_directories(hlad-fuzz-${t}-replay PRIVATE ${PROJECT_SOURCE_DIR} ${HLAD_GENERATED_DIR})
  target_link_libraries(hlad-fuzz-${t}-replay PRIVATE ${hlad_fuzz_libs_${t}})
  hlad_host_target(hlad-fuzz-${t}-replay)
  add_test(NAME fuzz_replay_${t}
           COMMAND hlad-fuzz-${t}-replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 120 LABELS "unit;fuzz")
endforeach()

if(HLAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HLAD_FUZZ=ON needs clang (cmake -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  set(hlad_fuzz_cov -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                    -fno-sanitize-recover=all)
  foreach(lib hlad_firmware hlad_can_codec hlad_hal_loopback hlad_sim_loop hlad_sim_args)
    target_compile_options(${lib} PRIVATE ${hlad_fuzz_cov})
    target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
  endforeach()
  foreach(t ${hlad_fuzz_targets})
    add_executable(hlad-fuzz-${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
    target_include_directories(hlad-fuzz-${t} PRIVATE ${PROJECT_SOURCE_DIR} ${HLAD_GENERATED_DIR})
    target_link_libraries(hlad-fuzz-${t} PRIVATE ${hlad_fuzz_libs_${t}})
    target_compile_options(hlad-fuzz-${t} PRIVATE -g -fsanitize=fuzzer,address,undefined
                           -fno-sanitize=vptr -fno-sanitize-recover=all)
    target_link_options(hlad-fuzz-${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()

# The DBC parser's seeds are made at build time from the DBCs they stand for (can_dbc/hlad.dbc and
# the layout-test DBC), so no checked-in copy can drift. fuzz_replay_dbc runs the parser harness
# (can_dbc/dbcgen/fuzz_dbc.cpp) on them in every build; hlad-fuzz-dbc starts from them.
set(HLAD_FUZZ_DBC_SEEDS ${CMAKE_BINARY_DIR}/fuzz-seeds/dbc)
set(hlad_dbc_seed_sources ${HLAD_DBC_FILE} ${PROJECT_SOURCE_DIR}/tests/can_dbc/layouts.dbc)
add_custom_command(
  OUTPUT ${HLAD_FUZZ_DBC_SEEDS}/hlad.dbc ${HLAD_FUZZ_DBC_SEEDS}/layouts.dbc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HLAD_FUZZ_DBC_SEEDS}
  COMMAND ${CMAKE_COMMAND} -E copy ${hlad_dbc_seed_sources} ${HLAD_FUZZ_DBC_SEEDS}
  DEPENDS ${hlad_dbc_seed_sources}
  COMMENT "DBC fuzz seeds from can_dbc/hlad.dbc and tests/can_dbc/layouts.dbc")
add_custom_target(hlad_fuzz_dbc_seeds ALL DEPENDS ${HLAD_FUZZ_DBC_SEEDS}/hlad.dbc ${HLAD_FUZZ_DBC_SEEDS}/layouts.dbc)
add_executable(hlad-fuzz-dbc-replay ${PROJECT_SOURCE_DIR}/can_dbc/dbcgen/fuzz_dbc.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
target_link_libraries(hlad-fuzz-dbc-replay PRIVATE hlad_dbc_parser)
hlad_host_target(hlad-fuzz-dbc-replay)
add_dependencies(hlad-fuzz-dbc-replay hlad_fuzz_dbc_seeds)
add_test(NAME fuzz_replay_dbc COMMAND hlad-fuzz-dbc-replay ${HLAD_FUZZ_DBC_SEEDS})
set_tests_properties(fuzz_replay_dbc PROPERTIES TIMEOUT 120 LABELS "unit;fuzz")
if(HLAD_FUZZ)
  add_dependencies(hlad-fuzz-dbc hlad_fuzz_dbc_seeds)
endif()
