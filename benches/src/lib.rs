//! Criterion benchmarks of the fdem solver live in `benches/`; this library is empty.
