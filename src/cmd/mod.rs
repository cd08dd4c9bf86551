//! One module per subcommand; each has an `Args` struct and a `run` function.

/// `println!` that does not panic when stdout is closed (`geosem run |
/// head`): the command goes on, and saves what it learned; the rest of its
/// output is dropped.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// `print!` the same way.
macro_rules! put {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}
pub mod bench;
#[cfg(feature = "onnx")]
pub mod detect;
pub mod knowledge;
pub mod learn;
pub mod play;
#[cfg(feature = "ros")]
pub mod ros;
pub mod rules;
pub mod run;
pub mod watch;
pub mod world;
