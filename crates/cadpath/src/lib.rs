//! CAD assembly → cell model → pick-and-place tasks → checked trajectories → INFORM jobs (not yet built; see issue 5).
