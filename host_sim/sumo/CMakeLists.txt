# SUMO behind the World seam (host_sim/sumo/README.md). hlad_sim_sumo holds no SUMO symbol: it
# dlopens one of two modules, libhlad_sumo_inproc.so (libsumocpp, SUMO in this process) or
# libhlad_sumo_traci.so (libtracicpp, a TraCI client), built into lib/ beside bin/; so the other
# hlad-sim commands never load SUMO, and `traffic` says so where SUMO is missing. The Debian
# packages sumo and sumo-tools (tools/deps.sh) give the libraries, the headers and the CMake
# package in SUMO's share directory.
find_package(SUMO CONFIG REQUIRED PATHS /usr/share/sumo/cmake)
find_program(HLAD_NETCONVERT netconvert REQUIRED)
get_filename_component(HLAD_SUMO_HOME ${SUMO_DIR} DIRECTORY)

add_library(hlad_sim_sumo STATIC object_selection.cpp sumo_library.cpp sumo_traffic.cpp sumo_world.cpp)
target_link_libraries(hlad_sim_sumo PUBLIC hlad_sim_loop ${CMAKE_DL_LIBS})
hlad_host_target(hlad_sim_sumo)

foreach(link inproc traci)
  add_library(hlad_sumo_${link} MODULE sumo_${link}.cpp)
  target_include_directories(hlad_sumo_${link} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(hlad_sumo_${link} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  hlad_host_target(hlad_sumo_${link})
endforeach()
target_link_libraries(hlad_sumo_inproc PRIVATE SUMO::libsumocpp)
target_link_libraries(hlad_sumo_traci PRIVATE SUMO::libtracicpp)
add_dependencies(hlad_sim_sumo hlad_sumo_inproc hlad_sumo_traci)

# The study's roads' networks (host_sim/sumo/road.hpp: the default road, the curve, the
# three-lane motorway), each built from its checked-in sources (never checked in itself), and a
# SUMO configuration to watch the default road: sumo-gui --remote-port 8813 -c build/sumo/road.sumocfg.
set(HLAD_TRAFFIC_DATA ${CMAKE_BINARY_DIR}/sumo CACHE INTERNAL "")
set(HLAD_TRAFFIC_DEMAND ${CMAKE_CURRENT_SOURCE_DIR}/demand CACHE INTERNAL "")
set(hlad_traffic_nets)
foreach(net road curve motorway3)
  add_custom_command(
    OUTPUT ${HLAD_TRAFFIC_DATA}/${net}.net.xml
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HLAD_TRAFFIC_DATA}
    COMMAND ${CMAKE_COMMAND} -E env SUMO_HOME=${HLAD_SUMO_HOME} ${HLAD_NETCONVERT}
            --node-files ${CMAKE_CURRENT_SOURCE_DIR}/road/${net}.nod.xml
            --edge-files ${CMAKE_CURRENT_SOURCE_DIR}/road/${net}.edg.xml
            --offset.disable-normalization true --no-turnarounds true --output.street-names false
            -o ${HLAD_TRAFFIC_DATA}/${net}.net.xml --no-warnings true
    DEPENDS road/${net}.nod.xml road/${net}.edg.xml
    COMMENT "netconvert: the traffic road ${net}")
  list(APPEND hlad_traffic_nets ${HLAD_TRAFFIC_DATA}/${net}.net.xml)
endforeach()
configure_file(road/road.sumocfg.in ${HLAD_TRAFFIC_DATA}/road.sumocfg @ONLY)
add_custom_target(hlad_traffic_net ALL DEPENDS ${hlad_traffic_nets})
add_dependencies(hlad_sim_sumo hlad_traffic_net)
