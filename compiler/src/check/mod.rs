//! Semantic checks: [`sema`] (names, overloads, types) then [`freq`]
//! (frequency inference).

pub mod freq;
pub(crate) mod prints;
pub mod sema;
