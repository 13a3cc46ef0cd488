# Calibration (issue 9): NLopt (Debian libnlopt-dev, tools/deps.sh) and the parameter file's
# parser/writer; the source tree's parameter file is what `hlad-sim calibrate --write` updates.
find_package(NLopt REQUIRED)
target_link_libraries(hlad_sim_lib PUBLIC NLopt::nlopt hlad_params_file)
target_compile_definitions(hlad_sim_lib PRIVATE
                           HLAD_PARAMS_FILE="${PROJECT_SOURCE_DIR}/firmware/params/hlad.params")
