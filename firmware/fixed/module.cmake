# Fixed-point numerics: the Q-format type, the signal formats, the transcendental functions, the
# wide-integer helpers and the compile-time math that folds the parameter file.
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/fixmath.cpp ${CMAKE_CURRENT_LIST_DIR}/wide.cpp
                                     ${CMAKE_CURRENT_LIST_DIR}/isqrt_words.cpp)
