# In-process loopback bus (host and arm; core rules).
add_library(hlad_hal_loopback STATIC ${CMAKE_CURRENT_LIST_DIR}/loopback.cpp)
hlad_core_target(hlad_hal_loopback)
target_link_libraries(hlad_hal_loopback PUBLIC hlad_hal)
