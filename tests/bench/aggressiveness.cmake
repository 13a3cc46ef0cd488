# bench_aggressiveness.cpp compares the table lookup with one exact inference, ours and fuzzylite's.
find_library(FUZZYLITE_LIBRARY fuzzylite REQUIRED)   # libfuzzylite-dev (host only)
find_path(FUZZYLITE_INCLUDE_DIR fl/Headers.h REQUIRED)
target_link_libraries(hlad-bench PRIVATE ${FUZZYLITE_LIBRARY})
target_include_directories(hlad-bench PRIVATE ${FUZZYLITE_INCLUDE_DIR})
