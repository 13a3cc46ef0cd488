# Fault injection (host_sim/loop/faults.hpp): the fault SPEC parser, the injector on the bus path, and the
# fault matrix in the embedded default (host_sim/experiments/fault_matrix.hpp): the classic 36 rows,
# the subset of every kind x start x both sets x HLM-A/HLM-B at 0.2 and 5 s, and the 5 s examples
# that opened the minimal-risk work, with their checks: the host never hits anything, no collision
# with the IDM competitors, safe mode within the message timeout + one cycle, spoofing detected at
# the actuators, normal operation afterwards.
hlad_add_test(test_faults SOURCES test_faults.cpp LIBS hlad_sim_experiments LABELS sim TIMEOUT 240)
