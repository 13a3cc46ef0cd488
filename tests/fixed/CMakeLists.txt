hlad_add_test(test_fixed SOURCES test_fixed.cpp LIBS hlad_firmware)
hlad_add_test(test_fixmath SOURCES test_fixmath.cpp LIBS hlad_firmware)
