//! Tokens of a rules file, each with the line and column it starts at.

use crate::error::{Diagnostic, Pos, Problem};

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Tok {
    Ident(String),
    /// `$name`: a parameter.
    Param(String),
    /// `.decl`, `.input`, `.output` (the word after the dot).
    Directive(String),
    Int(i64),
    Float(f64),
    /// A string's characters, each with its position (for holes' errors).
    Str(Vec<(char, Pos)>),
    Punct(&'static str),
    Eof,
}

impl Tok {
    /// How the token reads in an error message.
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Param(s) => format!("`${s}`"),
            Tok::Directive(s) => format!("`.{s}`"),
            Tok::Int(n) => format!("`{n}`"),
            Tok::Float(f) => format!("`{f:?}`"),
            Tok::Str(_) => "a string".into(),
            Tok::Punct(p) => format!("`{p}`"),
            Tok::Eof => "the end of the file".into(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub pos: Pos,
}

/// Longest first, so that `:-` is not read as `:` `-`.
const PUNCT: [&str; 20] = [
    ":-", "!=", "<=", ">=", "==", "(", ")", ",", ".", ":", "!", "=", "<", ">", "+", "-", "*", "/",
    "{", "}",
];

pub(crate) fn lex(src: &str) -> Result<Vec<Token>, Diagnostic> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1u32, 1u32);
    // Advance over `n` characters, keeping line and column.
    let step = |i: &mut usize, line: &mut u32, col: &mut u32, n: usize| {
        for _ in 0..n {
            if chars.get(*i) == Some(&'\n') {
                *line += 1;
                *col = 1;
            } else {
                *col += 1;
            }
            *i += 1;
        }
    };
    while i < chars.len() {
        let c = chars[i];
        let pos = Pos { line, col };
        let next = chars.get(i + 1).copied();
        if c.is_whitespace() {
            step(&mut i, &mut line, &mut col, 1);
        } else if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                step(&mut i, &mut line, &mut col, 1);
            }
        } else if c == '/' && next == Some('*') {
            step(&mut i, &mut line, &mut col, 2);
            loop {
                if i >= chars.len() {
                    return Err(Diagnostic::new(pos, Problem::UnterminatedComment));
                }
                if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    step(&mut i, &mut line, &mut col, 2);
                    break;
                }
                step(&mut i, &mut line, &mut col, 1);
            }
        } else if c == '"' {
            step(&mut i, &mut line, &mut col, 1);
            let mut text = Vec::new();
            loop {
                let Some(&ch) = chars.get(i) else {
                    return Err(Diagnostic::new(pos, Problem::UnterminatedString));
                };
                let at = Pos { line, col };
                match ch {
                    '"' => {
                        step(&mut i, &mut line, &mut col, 1);
                        break;
                    }
                    '\n' => return Err(Diagnostic::new(pos, Problem::UnterminatedString)),
                    '\\' => {
                        let esc = match chars.get(i + 1) {
                            Some('"') => '"',
                            Some('\\') => '\\',
                            Some('n') => '\n',
                            Some('t') => '\t',
                            other => {
                                return Err(Diagnostic::new(
                                    at,
                                    Problem::BadEscape(other.copied().unwrap_or(' ')),
                                ))
                            }
                        };
                        text.push((esc, at));
                        step(&mut i, &mut line, &mut col, 2);
                    }
                    _ => {
                        text.push((ch, at));
                        step(&mut i, &mut line, &mut col, 1);
                    }
                }
            }
            out.push(Token {
                tok: Tok::Str(text),
                pos,
            });
        } else if c.is_ascii_digit() {
            let start = i;
            while i < chars.len() && chars[i].is_ascii_digit() {
                step(&mut i, &mut line, &mut col, 1);
            }
            // `1.5` is a float; `f(1).` ends a fact after the integer 1.
            let mut float = false;
            if chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()) {
                float = true;
                step(&mut i, &mut line, &mut col, 1);
                while i < chars.len() && chars[i].is_ascii_digit() {
                    step(&mut i, &mut line, &mut col, 1);
                }
            }
            if matches!(chars.get(i), Some('e' | 'E')) {
                let sign = matches!(chars.get(i + 1), Some('+' | '-')) as usize;
                if chars.get(i + 1 + sign).is_some_and(|d| d.is_ascii_digit()) {
                    float = true;
                    step(&mut i, &mut line, &mut col, 1 + sign);
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        step(&mut i, &mut line, &mut col, 1);
                    }
                }
            }
            let text: String = chars[start..i].iter().collect();
            let tok = if float {
                // 1e999 reads as infinity, which no literal can be.
                text.parse()
                    .ok()
                    .filter(|f: &f64| f.is_finite())
                    .map(Tok::Float)
            } else {
                text.parse().map(Tok::Int).ok()
            };
            match tok {
                Some(tok) => out.push(Token { tok, pos }),
                None => return Err(Diagnostic::new(pos, Problem::BadNumber(text))),
            }
        } else if c.is_alphabetic()
            || c == '_'
            || ((c == '$' || c == '.') && next.is_some_and(is_ident_start))
        {
            let sigil = (c == '$' || c == '.').then_some(c);
            if sigil.is_some() {
                step(&mut i, &mut line, &mut col, 1);
            }
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                step(&mut i, &mut line, &mut col, 1);
            }
            let word: String = chars[start..i].iter().collect();
            let tok = match sigil {
                Some('$') => Tok::Param(word),
                Some(_) => Tok::Directive(word),
                None => Tok::Ident(word),
            };
            out.push(Token { tok, pos });
        } else {
            let rest: String = chars[i..chars.len().min(i + 2)].iter().collect();
            let Some(p) = PUNCT.iter().find(|p| rest.starts_with(**p)) else {
                return Err(Diagnostic::new(pos, Problem::BadCharacter(c)));
            };
            step(&mut i, &mut line, &mut col, p.chars().count());
            out.push(Token {
                tok: Tok::Punct(p),
                pos,
            });
        }
    }
    out.push(Token {
        tok: Tok::Eof,
        pos: Pos { line, col },
    });
    Ok(out)
}

fn is_ident_start(c: char) -> bool {
    c.is_alphabetic() || c == '_'
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(src: &str) -> Vec<Tok> {
        lex(src).unwrap().into_iter().map(|t| t.tok).collect()
    }

    #[test]
    fn a_float_needs_a_digit_after_the_dot_so_a_fact_can_end_on_an_integer() {
        assert_eq!(
            toks("f(1). g(0.5)."),
            vec![
                Tok::Ident("f".into()),
                Tok::Punct("("),
                Tok::Int(1),
                Tok::Punct(")"),
                Tok::Punct("."),
                Tok::Ident("g".into()),
                Tok::Punct("("),
                Tok::Float(0.5),
                Tok::Punct(")"),
                Tok::Punct("."),
                Tok::Eof
            ]
        );
    }

    #[test]
    fn directives_parameters_and_rule_arrows_are_single_tokens() {
        assert_eq!(
            toks(".decl $alpha :- != <="),
            vec![
                Tok::Directive("decl".into()),
                Tok::Param("alpha".into()),
                Tok::Punct(":-"),
                Tok::Punct("!="),
                Tok::Punct("<="),
                Tok::Eof
            ]
        );
    }

    #[test]
    fn comments_are_skipped_and_positions_count_lines_and_columns() {
        let t = lex("// a\n  /* b\n */ x").unwrap();
        assert_eq!(t[0].tok, Tok::Ident("x".into()));
        assert_eq!(t[0].pos, Pos { line: 3, col: 5 });
    }

    #[test]
    fn an_unterminated_string_is_reported_where_it_starts() {
        let e = lex("f(\"abc\n").unwrap_err();
        assert_eq!(e.pos, Pos { line: 1, col: 3 });
        assert_eq!(e.problem, Problem::UnterminatedString);
    }

    #[test]
    fn a_number_too_large_for_its_type_is_an_error() {
        let e = lex("f(1e999).").unwrap_err();
        assert_eq!(e.problem, Problem::BadNumber("1e999".into()));
        let e = lex("f(99999999999999999999).").unwrap_err();
        assert_eq!(e.pos, Pos { line: 1, col: 3 });
    }

    #[test]
    fn a_stray_character_is_named() {
        let e = lex("f(x) :- g(x); ").unwrap_err();
        assert_eq!(e.pos, Pos { line: 1, col: 13 });
        assert_eq!(e.problem, Problem::BadCharacter(';'));
    }
}
