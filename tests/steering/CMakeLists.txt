hlad_add_test(test_steering SOURCES test_steering.cpp LIBS hlad_firmware)
hlad_add_test(test_lane_path SOURCES test_lane_path.cpp LIBS hlad_firmware)
