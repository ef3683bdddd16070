//! Reference cases: the scenes that the physics tests, the examples and `sph bench accuracy`
//! share, each with its error measure against the reference data in `shared/refdata/`.
//!
//! - [`martin_moyce`]: the Martin & Moyce (1952) dam break and its surge-front error;
//! - [`hydrostatic`]: the pysph still tank (Adami, Hu & Adams 2012, §6) and its pressure error;
//! - [`taylor_green`]: the 2-D Taylor–Green vortex at Re = 100 as a thin periodic slab, and its
//!   kinetic-energy decay error.
//!
//! No I/O, like the rest of the crate: a reference table comes in as text ([`Table::parse`]),
//! read by the caller from [`REFDATA_DIR`] or wherever it keeps the files.

pub mod hydrostatic;
pub mod martin_moyce;
mod table;
pub mod taylor_green;

pub use table::{Table, TableError, interp};

/// `shared/refdata/` beside the checkout, where the reference tables of the cases live (a
/// path fixed at compile time; nothing here reads it).
pub const REFDATA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/refdata");
