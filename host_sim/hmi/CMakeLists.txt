# The person in the loop: the SDL2 view and inputs (SDL2, SDL2_ttf through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HLAD_SDL2 REQUIRED IMPORTED_TARGET sdl2 SDL2_ttf)
add_library(hlad_sim_hmi STATIC drive.cpp inputs.cpp viewer.cpp watch.cpp)
target_link_libraries(hlad_sim_hmi PUBLIC hlad_sim_loop PkgConfig::HLAD_SDL2)
hlad_host_target(hlad_sim_hmi)
