# Fault injection (host_sim/loop/faults.hpp): the fault SPEC parser, the injector on the bus path, and the
# fault matrix in the embedded default (every kind x lane change in progress / lane keeping x
# HLM-A/HLM-B) with its checks: no collision, safe mode within the message timeout + one cycle,
# spoofing detected at the actuators, normal operation afterwards.
hlad_add_test(test_faults SOURCES test_faults.cpp LIBS hlad_sim_experiments LABELS sim TIMEOUT 240)
