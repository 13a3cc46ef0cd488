# Model parameters: firmware/params/hlad.params -> ${HLAD_GENERATED_DIR}/hlad/params.hpp
add_library(hlad_params_file STATIC ${CMAKE_CURRENT_LIST_DIR}/params_file.cpp)
target_include_directories(hlad_params_file PUBLIC ${PROJECT_SOURCE_DIR})
hlad_host_target(hlad_params_file)
add_executable(hlad-paramgen ${CMAKE_CURRENT_LIST_DIR}/paramgen.cpp)
target_link_libraries(hlad-paramgen PRIVATE hlad_params_file)
hlad_host_target(hlad-paramgen)
