//! Benchmarks live in `benches/benches/`; this crate exists so cargo builds them.
