//! Time integration: local non-viscous damping (seed eq. 9), central
//! differences (eqs. 10-11) and the stable time step (eqs. 12-14).

pub mod damping;
pub mod integrate;
pub mod timestep;
