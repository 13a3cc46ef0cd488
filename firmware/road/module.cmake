# The road's lanes (count, centres, edges) from [road] of the parameter file: one computation for
# the decision and the cycle.
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/lanes.cpp)
