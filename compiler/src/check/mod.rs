//! Semantic checks: [`sema`] (names, overloads, types) then [`freq`]
//! (frequency inference).

pub mod freq;
pub mod sema;
