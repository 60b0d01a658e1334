//! Time integrators for linear time-invariant systems (the seed 000 listing and its kin).
