//! Criterion benchmarks of the hfic workspace: see `dynamics.rs` (`cargo bench -p hfic-benches
//! --bench dynamics`) and `scripts/bench_compare.py` for the side-by-side with Pinocchio.
