# Single-track kinematic vehicle model (Eq. 1-4).
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/vehicle_model.cpp)
