//! Integration tests of the solver core: one test binary, one module per
//! concern.

mod cli;
mod rigid_motion;
mod scene_errors;
mod timestep;
