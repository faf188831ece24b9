//! Time integration: local non-viscous damping (seed eq. 9), central
//! differences (eqs. 10-11), the stable time step (eqs. 12-14) and the
//! nodal fictitious masses of static relaxation.

pub mod damping;
pub mod integrate;
pub mod mass;
pub mod search;
pub mod timestep;
