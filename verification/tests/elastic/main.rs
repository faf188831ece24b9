//! Elastic verification against analytic solutions (springs intact).

mod patch;
mod uniaxial;
