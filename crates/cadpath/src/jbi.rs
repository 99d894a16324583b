//! INFORM jobs.
