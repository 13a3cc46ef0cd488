hlad_add_test(test_steering SOURCES test_steering.cpp LIBS hlad_firmware)
hlad_add_test(test_lane_path SOURCES test_lane_path.cpp LIBS hlad_firmware)
# The learner's bounds on the simulator's plant (its disturbance paths): links the sim's loop layer.
hlad_add_test(test_belcm_bounds SOURCES test_belcm_bounds.cpp LIBS hlad_sim_loop)
