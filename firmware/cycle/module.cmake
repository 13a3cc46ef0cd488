# The ECU cycle (wires every module to the CAN bus through the HAL interface only).
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/ecu.cpp ${CMAKE_CURRENT_LIST_DIR}/secured_links.cpp
                                     ${CMAKE_CURRENT_LIST_DIR}/lateral_speed.cpp)
# hlad-ecu: the host build of the cycle on SocketCAN (firmware/cycle/host/).
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_LIST_DIR}/host/hlad_ecu.cmake)
endif()
