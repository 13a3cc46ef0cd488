# hlad-sim, the host simulator, in four layers, each its own target; a layer includes and links
# only the layers below it (host_sim/README.md):
#   loop/         hlad_sim_loop         plant, worlds, vehicle bus, ECU links, faults, metrics, files
#   sumo/         hlad_sim_sumo         SUMO's traffic as a world (modules loaded at run time)
#   experiments/  hlad_sim_experiments  tables, plots, report, calibration (NLopt), fault matrix
#   hmi/          hlad_sim_hmi          viewer, drive, inputs, mappings (SDL2)
#   cli/          hlad_sim_args         argument parsing;  hlad-sim  the command line
add_subdirectory(loop)
add_subdirectory(sumo)
add_subdirectory(experiments)
add_subdirectory(hmi)
add_subdirectory(cli)
