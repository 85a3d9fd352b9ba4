//! diveplane: simulation and fin control of the dive-plane (heave and pitch)
//! motion of small bio-inspired underwater vehicles, after Singh & Bandyopadhyay,
//! "Biologically-Inspired Bodies Under Surface Waves, Part 2" (ASME J. Fluids Eng., 1999).
//!
//! The layout follows the paper: [`vehicle`] (Eq. 1, 5, 6), [`analysis`] (Eq. 40-43),
//! [`control`] (command generators, Eq. 8, and the dorsal-only law, Eq. 44-57),
//! [`disturbance`] (Eq. 2 and Section C), [`sim`] (integrators and the closed loop),
//! [`scenario`] (input files), [`output`] (CSV, JSON, figures, report), [`foils`] (Eq. 3-4),
//! and [`sweep`] (Monte-Carlo robustness campaigns).
#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod config;
pub mod control;
pub mod disturbance;
pub mod foils;
pub mod math;
pub mod output;
pub mod scenario;
pub mod sim;
pub mod sweep;
pub mod vehicle;
