//! cbf-stack facade.
