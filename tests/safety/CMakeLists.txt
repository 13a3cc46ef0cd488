# Safety checks added because a mutant survived (tools/mutation.py): the ECU must not use the data
# of a frame its supervisor rejected.
hlad_add_test(test_rejected_data SOURCES test_rejected_data.cpp LIBS hlad_firmware hlad_hal_loopback)
