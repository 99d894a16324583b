//! The simulated robot cell plant (not yet built; see issue 4).
