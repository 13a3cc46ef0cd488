// The qemu image's kernel bench (make bench-arm, also printed by make image-test): each kernel
// call bracketed by hlad_bench_begin/end, named in order by "bench_kernel[i] NAME" lines; one
// full fixed-point game solve also bracketed by hlad_solve_begin/end.
#pragma once

namespace hlad::target::bench {
// Runs the bench; false when a self-check failed (none at present: the results are printed).
bool run();
}  // namespace hlad::target::bench
