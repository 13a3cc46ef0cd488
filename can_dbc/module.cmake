# The DBC (can_dbc/hlad.dbc) is the one source of truth for the CAN frames. hlad-dbcgen (host
# tool, C++17) turns it into hlad/can_codec.hpp + can_codec.cpp (firmware code, library
# hlad_can_codec) and hlad/can_codec_ops.hpp (a table-driven face for host tests and tools).
# In the cross build the host build's hlad-dbcgen is used (HLAD_HOST_BIN), like paramgen.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(hlad_dbc_parser STATIC ${CMAKE_CURRENT_LIST_DIR}/dbcgen/dbc.cpp)
  target_include_directories(hlad_dbc_parser PUBLIC ${CMAKE_CURRENT_LIST_DIR}/..)
  target_compile_features(hlad_dbc_parser PUBLIC cxx_std_17)
  hlad_host_target(hlad_dbc_parser)
  add_executable(hlad-dbcgen ${CMAKE_CURRENT_LIST_DIR}/dbcgen/main.cpp)
  target_link_libraries(hlad-dbcgen PRIVATE hlad_dbc_parser)
  hlad_host_target(hlad-dbcgen)
  # libFuzzer on the parser + checker (clang): cmake -DHLAD_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14
  option(HLAD_FUZZ "Build the libFuzzer target hlad-fuzz-dbc (needs clang)" OFF)
  if(HLAD_FUZZ)
    add_executable(hlad-fuzz-dbc ${CMAKE_CURRENT_LIST_DIR}/dbcgen/fuzz_dbc.cpp ${CMAKE_CURRENT_LIST_DIR}/dbcgen/dbc.cpp)
    target_include_directories(hlad-fuzz-dbc PRIVATE ${CMAKE_CURRENT_LIST_DIR}/..)
    target_compile_options(hlad-fuzz-dbc PRIVATE -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(hlad-fuzz-dbc PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
endif()

hlad_tool(HLAD_DBCGEN hlad-dbcgen)
set(HLAD_DBC_FILE ${CMAKE_CURRENT_LIST_DIR}/hlad.dbc CACHE INTERNAL "")
set(HLAD_CAN_CODEC_OUTPUTS
  ${HLAD_GENERATED_DIR}/hlad/can_codec.hpp
  ${HLAD_GENERATED_DIR}/hlad/can_codec.cpp
  ${HLAD_GENERATED_DIR}/hlad/can_codec_ops.hpp)
add_custom_command(
  OUTPUT ${HLAD_CAN_CODEC_OUTPUTS}
  COMMAND ${HLAD_DBCGEN} ${HLAD_DBC_FILE}
          --header ${HLAD_GENERATED_DIR}/hlad/can_codec.hpp
          --source ${HLAD_GENERATED_DIR}/hlad/can_codec.cpp
          --ops ${HLAD_GENERATED_DIR}/hlad/can_codec_ops.hpp
  DEPENDS ${HLAD_DBC_FILE} ${HLAD_DBCGEN_DEPENDS}
  COMMENT "Generating hlad/can_codec.{hpp,cpp} from hlad.dbc")
add_custom_target(hlad_can_codec_header DEPENDS ${HLAD_CAN_CODEC_OUTPUTS})

# The codec is firmware: core flags (-Werror, no exceptions/RTTI), same on host and target.
add_library(hlad_can_codec STATIC ${HLAD_GENERATED_DIR}/hlad/can_codec.cpp)
hlad_core_target(hlad_can_codec)
target_include_directories(hlad_can_codec PUBLIC ${CMAKE_CURRENT_LIST_DIR}/.. ${HLAD_GENERATED_DIR})
add_dependencies(hlad_can_codec hlad_can_codec_header)
# Firmware modules (supervisor, cycle) include hlad/can_codec.hpp and call pack/unpack.
add_dependencies(hlad_firmware hlad_can_codec_header)
target_link_libraries(hlad_firmware PUBLIC hlad_can_codec)
