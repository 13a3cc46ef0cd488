hlad_add_test(test_fixed SOURCES test_fixed.cpp LIBS hlad_firmware)
hlad_add_test(test_fixmath SOURCES test_fixmath.cpp LIBS hlad_firmware)
hlad_add_test(test_wide SOURCES test_wide.cpp LIBS hlad_firmware)
hlad_add_test(test_compile_time SOURCES test_compile_time.cpp LIBS hlad_firmware)
