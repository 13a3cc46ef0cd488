# The simulator: metrics, plant, scenarios (fast, no ECU); closed-loop runs with the ECU cycle.
hlad_add_test(test_sim_metrics SOURCES test_sim_metrics.cpp LIBS hlad_sim_lib LABELS sim)
