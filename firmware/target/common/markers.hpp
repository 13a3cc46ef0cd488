// Marker functions for the instruction-count plugin (tools/insncount): the plugin records the
// instructions executed between the entry of a *_begin and the entry of the matching *_end.
// Empty, noinline and noipa so each call stays a call at its own address.
#pragma once

extern "C" {
void hlad_cycle_begin(void);  // around each ECU cycle
void hlad_cycle_end(void);
void hlad_solve_begin(void);  // around one full game solve (all slices)
void hlad_solve_end(void);
void hlad_bench_begin(void);  // around each bench kernel call, in the order the image prints
void hlad_bench_end(void);
}
