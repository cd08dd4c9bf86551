//! The names the engine matches in what the rules derive (plans, areas,
//! the `continue_` rules), defined once in engine/build_support/names.rs:
//! the build checks rules/policy.dl against the same definitions.

include!("../build_support/names.rs");
