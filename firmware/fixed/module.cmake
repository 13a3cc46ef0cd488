# Fixed-point numerics: the Q-format type, the signal formats and the transcendental functions.
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/fixmath.cpp)
