//! The RTSL language server: diagnostics as you type, hover with type,
//! frequency and provenance, inlay hints with each declaration's frequency.
//! Only this crate knows the protocol; the analysis comes from
//! `rtsl-compiler`, run on the open buffer (includes from disk).

mod convert;
mod features;
mod server;

pub use server::run_stdio;
