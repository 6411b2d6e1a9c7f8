//! cbf-core (being written).
