hlad_add_test(test_decision SOURCES test_decision.cpp LIBS hlad_firmware)
