//! robot-kin (being written).
