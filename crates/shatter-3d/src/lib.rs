//! The 3D bonded-sphere model (docs/model.md §3, Carmona–Wittel–Kun–Herrmann type)
//! and the impact experiment.

pub mod beam;
pub mod bonds;
pub mod cache;
pub mod calibration;
pub mod config;
pub mod contact;
pub mod fragments;
pub mod impact;
pub mod lanes;
pub mod packing;
pub mod solid;
