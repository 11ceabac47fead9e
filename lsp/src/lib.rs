//! The RTSL language server: diagnostics as you type, frequencies and
//! costs made visible (semantic tokens, inlay hints, hover, code lenses),
//! navigation, rename, formatting and code actions. Only this crate knows
//! the protocol; the analysis comes from `rtsl-compiler`.

mod capabilities;
mod config;
mod convert;
mod diagnostics;
mod documents;
mod features;
mod format;
pub mod frames;
mod handlers;
mod index;
pub mod previews;
mod publish;
mod server;
mod snapshot;
mod state;
pub mod transport;
mod worker;

pub use server::{run_stdio, run_stdio_with, serve, serve_with};
