hlad_add_test(test_supervisor SOURCES test_supervisor.cpp LIBS hlad_firmware)
