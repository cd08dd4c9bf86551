//! One module per subcommand; each has an `Args` struct and a `run` function.
pub mod bench;
#[cfg(feature = "onnx")]
pub mod detect;
pub mod knowledge;
pub mod learn;
#[cfg(feature = "ros")]
pub mod ros;
pub mod rules;
pub mod run;
pub mod world;
