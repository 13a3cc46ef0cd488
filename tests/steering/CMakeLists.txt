hlad_add_test(test_steering SOURCES test_steering.cpp LIBS hlad_firmware)
hlad_add_test(test_lane_path SOURCES test_lane_path.cpp LIBS hlad_firmware)
# The learner's bounds on the simulator's plant (its disturbance paths): links the sim's loop layer.
hlad_add_test(test_belcm_bounds SOURCES test_belcm_bounds.cpp LIBS hlad_sim_loop)
# The bench's float BELCM twin (tests/bench/arm/float_kernels.cpp) against the double reference.
hlad_add_test(test_float_belcm SOURCES test_float_belcm.cpp ${PROJECT_SOURCE_DIR}/tests/bench/arm/float_kernels.cpp
              LIBS hlad_firmware)
