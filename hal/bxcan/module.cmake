# STM32F4 bxCAN peripheral (host for the fake-register tests, arm for the ECU; core rules).
add_library(hlad_hal_bxcan STATIC ${CMAKE_CURRENT_LIST_DIR}/bxcan.cpp)
hlad_core_target(hlad_hal_bxcan)
target_link_libraries(hlad_hal_bxcan PUBLIC hlad_hal)
