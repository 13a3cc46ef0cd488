# The SDL2 view (hlad-sim watch / drive): SDL2 and SDL2_ttf through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HLAD_SDL2 REQUIRED IMPORTED_TARGET sdl2 SDL2_ttf)
target_link_libraries(hlad_sim_lib PUBLIC PkgConfig::HLAD_SDL2)
