hlad_add_test(test_steering SOURCES test_steering.cpp LIBS hlad_firmware)
