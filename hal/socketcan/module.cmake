# Linux SocketCAN backend (host only: it needs the Linux socket API).
if(NOT CMAKE_CROSSCOMPILING)
  add_library(hlad_hal_socketcan STATIC ${CMAKE_CURRENT_LIST_DIR}/socketcan.cpp)
  hlad_core_target(hlad_hal_socketcan)
  target_link_libraries(hlad_hal_socketcan PUBLIC hlad_hal)
endif()
