# Human-like lateral control: two-point preview + BELCM + neuromuscular lag + output limits, and the
# near point's lane-change path.
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/steering.cpp ${CMAKE_CURRENT_LIST_DIR}/lane_path.cpp)
