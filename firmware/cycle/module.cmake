# The ECU cycle (wires every module to the CAN bus through the HAL interface only).
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/ecu.cpp)
# Modules that land while the cycle is integrated: wired when their folder has a module.cmake.
foreach(hlad_mod decision steering)
  string(TOUPPER ${hlad_mod} hlad_mod_upper)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/../${hlad_mod}/module.cmake)
    target_compile_definitions(hlad_firmware PUBLIC HLAD_HAVE_${hlad_mod_upper}=1)
  else()
    target_compile_definitions(hlad_firmware PUBLIC HLAD_HAVE_${hlad_mod_upper}=0)
  endif()
endforeach()
# hlad-ecu: the host build of the cycle on SocketCAN (firmware/cycle/host/).
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_LIST_DIR}/host/hlad_ecu.cmake)
endif()
