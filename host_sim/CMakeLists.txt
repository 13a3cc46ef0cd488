# hlad-sim: the host simulator and command line. Sources: host_sim/*.cpp; each cmd_*.cpp is a
# subcommand registered in main.cpp. Extra per-area settings may live in host_sim/*.cmake.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
file(GLOB HLAD_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM HLAD_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(hlad_sim_lib STATIC ${HLAD_SIM_SOURCES})
target_include_directories(hlad_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hlad_sim_lib PUBLIC hlad_firmware hlad_hal Eigen3::Eigen)
hlad_host_target(hlad_sim_lib)

add_executable(hlad-sim ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(hlad-sim PRIVATE hlad_sim_lib)
hlad_host_target(hlad-sim)

file(GLOB HLAD_SIM_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(module ${HLAD_SIM_MODULES})
  include(${module})
endforeach()
