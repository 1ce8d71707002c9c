//! Criterion benchmarks of the dualarm crates; the benchmarks themselves are in `benches/`.
//! Run them with `cargo bench -p dualarm-benches`.
