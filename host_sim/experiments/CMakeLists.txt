# The paper's experiments on the closed loop. The calibration fits with NLopt (Debian
# libnlopt-dev, tools/deps.sh) and writes the source tree's parameter file.
find_package(NLopt REQUIRED)
add_library(hlad_sim_experiments STATIC belcm_study.cpp calib_properties.cpp calibrate.cpp decision_map.cpp fault_matrix.cpp plot.cpp
            report.cpp tables.cpp traffic_episode.cpp traffic_metrics.cpp traffic_report.cpp traffic_study.cpp)
# hlad_reference: the steering's double reference, for the fixed-against-double property of a set.
target_link_libraries(hlad_sim_experiments PUBLIC hlad_sim_loop hlad_sim_sumo hlad_params_file NLopt::nlopt
                      PRIVATE hlad_reference)
target_compile_definitions(hlad_sim_experiments PRIVATE
                           HLAD_PARAMS_FILE="${PROJECT_SOURCE_DIR}/firmware/params/hlad.params")
hlad_host_target(hlad_sim_experiments)
