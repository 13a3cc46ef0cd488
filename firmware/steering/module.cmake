# Human-like lateral control: two-point preview + BELCM + neuromuscular lag + output limits (issue 4).
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/steering.cpp ${CMAKE_CURRENT_LIST_DIR}/lane_path.cpp)
