//! Deterministic mutants of a valid input file, for the tests that feed
//! each one to a parser and require a value or a located error, never a
//! panic. Included by path (`#[path = ...] mod mutate;`) from the crates'
//! tests, so that no crate depends on a fuzzing library.

// Each test crate that includes this uses a part of it.
#![allow(dead_code)]

/// Text that breaks YAML, Turtle and numbers in the ways people do.
const TOKENS: &[&str] = &[
    "-1e40",
    "1e400",
    "NaN",
    ".nan",
    ".inf",
    "-.inf",
    "-0",
    "99999999999999999999",
    "-7",
    "0.0",
    "\n  - ",
    "\n- ",
    ": ",
    ":",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "'",
    "#",
    "&a ",
    "*a",
    "!!binary ",
    "\t",
    "\u{0}",
    "\u{feff}",
    "é",
    "null",
    "~",
    "[]",
    "{}",
    "",
    ",",
    ".",
    ";",
    "<",
    ">",
    "@prefix",
    "^^",
    "_:",
    "\\",
    "\r\n",
    "    ",
    "true",
    "yes",
];

/// A splitmix64 stream: the same seed gives the same mutants everywhere.
pub(crate) struct Mutator {
    state: u64,
}

impl Mutator {
    pub(crate) fn new(seed: u64) -> Mutator {
        Mutator { state: seed }
    }

    pub(crate) fn next(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    pub(crate) fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `src` with one to three edits: a truncation, a deleted range, a
    /// character or token put in, a line repeated, or a number replaced.
    pub(crate) fn mutate(&mut self, src: &str) -> String {
        let mut s: Vec<char> = src.chars().collect();
        for _ in 0..1 + self.below(3) {
            let at = self.below(s.len() + 1);
            match self.below(6) {
                0 => s.truncate(at),
                1 => {
                    let end = (at + 1 + self.below(20)).min(s.len());
                    s.drain(at.min(end)..end);
                }
                2 if at < s.len() => {
                    let t: Vec<char> = TOKENS[self.below(TOKENS.len())].chars().collect();
                    s[at] = t.first().copied().unwrap_or(' ');
                }
                3 => {
                    let t = TOKENS[self.below(TOKENS.len())];
                    s.splice(at..at, t.chars());
                }
                4 => {
                    let text: String = s.iter().collect();
                    let lines: Vec<&str> = text.lines().collect();
                    if !lines.is_empty() {
                        let i = self.below(lines.len());
                        let mut out: Vec<&str> = lines.clone();
                        out.insert(i, lines[i]);
                        s = out.join("\n").chars().collect();
                    }
                }
                _ => {
                    // The next number from `at` on becomes a token.
                    if let Some(start) = (at..s.len()).find(|&i| s[i].is_ascii_digit()) {
                        let end = (start..s.len())
                            .find(|&i| !(s[i].is_ascii_digit() || s[i] == '.'))
                            .unwrap_or(s.len());
                        let t = TOKENS[self.below(10)];
                        s.splice(start..end, t.chars());
                    }
                }
            }
        }
        s.into_iter().collect()
    }
}
