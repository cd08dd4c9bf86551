//! Tokens to the syntax tree ([`crate::ast`]); the first syntax error ends
//! the parse.

use crate::ast::*;
use crate::error::{Diagnostic, Pos, Problem};
use crate::lex::{Tok, Token};
use crate::Type;

/// The words that start an aggregate after `var =`.
const AGGREGATES: [(&str, AggFn); 4] = [
    ("count", AggFn::Count),
    ("sum", AggFn::Sum),
    ("max", AggFn::Max),
    ("min", AggFn::Min),
];

pub(crate) fn parse(tokens: &[Token]) -> Result<Vec<Item>, Diagnostic> {
    let mut p = Parser {
        toks: tokens,
        at: 0,
    };
    let mut items = Vec::new();
    while p.peek() != &Tok::Eof {
        p.item(&mut items)?;
    }
    Ok(items)
}

struct Parser<'a> {
    toks: &'a [Token],
    at: usize,
}

type Parsed<T> = Result<T, Diagnostic>;

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        self.peek_at(0)
    }
    fn peek_at(&self, k: usize) -> &Tok {
        self.toks
            .get(self.at + k)
            .or(self.toks.last())
            .map_or(&Tok::Eof, |t| &t.tok)
    }
    fn pos(&self) -> Pos {
        self.toks
            .get(self.at)
            .or(self.toks.last())
            .map_or(Pos { line: 1, col: 1 }, |t| t.pos)
    }
    fn bump(&mut self) -> Token {
        let t = self.toks.get(self.at).cloned().unwrap_or(Token {
            tok: Tok::Eof,
            pos: self.pos(),
        });
        if self.at < self.toks.len() {
            self.at += 1;
        }
        t
    }
    fn is(&self, p: &str) -> bool {
        matches!(self.peek(), Tok::Punct(q) if *q == p)
    }
    fn eat(&mut self, p: &str) -> bool {
        let yes = self.is(p);
        if yes {
            self.at += 1;
        }
        yes
    }
    fn expected<T>(&self, what: &str) -> Parsed<T> {
        Err(Diagnostic::new(
            self.pos(),
            Problem::Syntax {
                expected: what.to_string(),
                found: self.peek().describe(),
            },
        ))
    }
    fn expect(&mut self, p: &str, what: &str) -> Parsed<()> {
        if self.eat(p) {
            Ok(())
        } else {
            self.expected(what)
        }
    }
    fn name(&mut self, what: &str) -> Parsed<Name> {
        match self.peek().clone() {
            Tok::Ident(text) => {
                let pos = self.bump().pos;
                Ok(Name { text, pos })
            }
            _ => self.expected(what),
        }
    }

    fn item(&mut self, items: &mut Vec<Item>) -> Parsed<()> {
        match self.peek().clone() {
            Tok::Directive(d) => {
                let pos = self.bump().pos;
                match d.as_str() {
                    "decl" => items.push(Item::Decl(self.decl()?)),
                    "input" | "output" => loop {
                        let n = self.name(&format!("a relation name after `.{d}`"))?;
                        items.push(if d == "input" {
                            Item::Input(n)
                        } else {
                            Item::Output(n)
                        });
                        if !self.eat(",") {
                            break;
                        }
                    },
                    _ => {
                        return Err(Diagnostic::new(
                            pos,
                            Problem::UnknownDirective(d.to_string()),
                        ))
                    }
                }
                Ok(())
            }
            Tok::Ident(_) => {
                let head = self.atom("a rule head")?;
                let body = if self.eat(":-") {
                    self.body()?
                } else {
                    Vec::new()
                };
                self.expect(
                    ".",
                    "`.` at the end of the rule (or `,` and more of its body)",
                )?;
                items.push(Item::Rule(Rule { head, body }));
                Ok(())
            }
            _ => self.expected("a rule, a fact or `.decl`/`.input`/`.output`"),
        }
    }

    fn decl(&mut self) -> Parsed<Decl> {
        let name = self.name("a relation name after `.decl`")?;
        self.expect("(", &format!("`(` and the columns of `{}`", name.text))?;
        let mut columns = Vec::new();
        if !self.eat(")") {
            loop {
                let col = self.name("a column name (`name: type`)")?;
                self.expect(":", &format!("`:` and the type of column `{}`", col.text))?;
                let tpos = self.pos();
                let tname = self.name("a type (number, float, symbol, text, ...)")?;
                let Some(ty) = Type::from_name(&tname.text) else {
                    return Err(Diagnostic::new(tpos, Problem::UnknownType(tname.text)));
                };
                columns.push(Column { name: col, ty });
                if self.eat(")") {
                    break;
                }
                self.expect(",", "`,` or `)` after a column")?;
            }
        }
        Ok(Decl { name, columns })
    }

    fn atom(&mut self, what: &str) -> Parsed<Atom> {
        let rel = self.name(what)?;
        self.expect("(", &format!("`(` after `{}`", rel.text))?;
        let mut args = Vec::new();
        if !self.eat(")") {
            loop {
                args.push(self.expr()?);
                if self.eat(")") {
                    break;
                }
                self.expect(
                    ",",
                    &format!("`,` or `)` in the arguments of `{}`", rel.text),
                )?;
            }
        }
        Ok(Atom { rel, args })
    }

    fn body(&mut self) -> Parsed<Vec<Literal>> {
        let mut body = vec![self.literal()?];
        while self.eat(",") {
            body.push(self.literal()?);
        }
        Ok(body)
    }

    fn literal(&mut self) -> Parsed<Literal> {
        if self.eat("!") {
            return Ok(Literal::Not(self.atom("a relation after `!`")?));
        }
        if let Tok::Ident(word) = self.peek() {
            let word = word.clone();
            if matches!(self.peek_at(1), Tok::Punct("(")) && word != "abs" {
                return Ok(Literal::Atom(self.atom("an atom")?));
            }
            if let (Tok::Punct("="), Tok::Ident(func)) = (self.peek_at(1), self.peek_at(2)) {
                let agg = AGGREGATES.iter().find(|(n, _)| n == func).map(|(_, f)| *f);
                let starts = matches!(self.peek_at(3), Tok::Punct(":") | Tok::Ident(_));
                if let (Some(func), true) = (agg, starts) {
                    return self.aggregate(func);
                }
            }
        }
        let pos = self.pos();
        let lhs = self.expr()?;
        let op = match self.peek() {
            Tok::Punct("=") => CmpOp::Eq,
            Tok::Punct("!=") => CmpOp::Ne,
            Tok::Punct("<") => CmpOp::Lt,
            Tok::Punct("<=") => CmpOp::Le,
            Tok::Punct(">") => CmpOp::Gt,
            Tok::Punct(">=") => CmpOp::Ge,
            Tok::Punct("==") => {
                return Err(Diagnostic::new(self.pos(), Problem::DoubleEquals));
            }
            _ => return self.expected("a comparison (`=`, `!=`, `<`, `<=`, `>`, `>=`)"),
        };
        self.bump();
        let rhs = self.expr()?;
        Ok(Literal::Compare { op, lhs, rhs, pos })
    }

    /// `var = count : { atom }` or `var = sum x : { atom }` (braces optional).
    fn aggregate(&mut self, func: AggFn) -> Parsed<Literal> {
        let pos = self.pos();
        let var = self.name("a variable")?;
        self.bump(); // `=`
        self.bump(); // the aggregate's name
        let over = match func {
            AggFn::Count => None,
            _ => Some(self.name(&format!(
                "the variable `{}` adds up or compares",
                func.name()
            ))?),
        };
        self.expect(":", &format!("`:` after `{}`", func.name()))?;
        let braced = self.eat("{");
        let atom = self.atom(&format!("the relation `{}` runs over", func.name()))?;
        if braced {
            self.expect("}", "`}` (an aggregate runs over one atom)")?;
        }
        Ok(Literal::Aggregate {
            var,
            func,
            over,
            atom,
            pos,
        })
    }

    fn expr(&mut self) -> Parsed<Expr> {
        let mut lhs = self.term()?;
        loop {
            let op = match self.peek() {
                Tok::Punct("+") => BinOp::Add,
                Tok::Punct("-") => BinOp::Sub,
                _ => return Ok(lhs),
            };
            let pos = self.bump().pos;
            let rhs = self.term()?;
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs), pos);
        }
    }

    fn term(&mut self) -> Parsed<Expr> {
        let mut lhs = self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Punct("*") => BinOp::Mul,
                Tok::Punct("/") => BinOp::Div,
                _ => return Ok(lhs),
            };
            let pos = self.bump().pos;
            let rhs = self.unary()?;
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs), pos);
        }
    }

    fn unary(&mut self) -> Parsed<Expr> {
        if self.is("-") {
            let pos = self.bump().pos;
            return Ok(match self.unary()? {
                Expr::Int(n, _) => Expr::Int(-n, pos),
                Expr::Float(f, _) => Expr::Float(-f, pos),
                e => Expr::Neg(Box::new(e), pos),
            });
        }
        self.primary()
    }

    fn primary(&mut self) -> Parsed<Expr> {
        let pos = self.pos();
        let e = match self.peek().clone() {
            Tok::Int(n) => Expr::Int(n, pos),
            Tok::Float(f) => Expr::Float(f, pos),
            Tok::Str(chars) => Expr::Str(template(&chars, pos)?),
            Tok::Param(text) => Expr::Param(Name { text, pos }),
            Tok::Ident(w) if w == "_" => Expr::Wildcard(pos),
            Tok::Ident(w) if matches!(self.peek_at(1), Tok::Punct("(")) => {
                if w != "abs" {
                    return Err(Diagnostic::new(pos, Problem::UnknownFunction(w)));
                }
                self.bump();
                self.bump();
                let e = self.expr()?;
                self.expect(")", "`)` after the argument of `abs`")?;
                return Ok(Expr::Abs(Box::new(e), pos));
            }
            Tok::Ident(text) => Expr::Var(Name { text, pos }),
            Tok::Punct("(") => {
                self.bump();
                let e = self.expr()?;
                self.expect(")", "`)`")?;
                return Ok(e);
            }
            _ => return self.expected("a value (a variable, `_`, a number, a string or `$param`)"),
        };
        self.bump();
        Ok(e)
    }
}

/// The text and holes of a string: `{name}`, `{name:plain}`; `{{` and `}}`
/// are braces.
fn template(chars: &[(char, Pos)], pos: Pos) -> Parsed<Template> {
    let mut parts = Vec::new();
    let mut text = String::new();
    let mut i = 0;
    while i < chars.len() {
        let (c, at) = chars[i];
        let next = chars.get(i + 1).map(|x| x.0);
        match c {
            '{' if next == Some('{') => {
                text.push('{');
                i += 2;
            }
            '}' if next == Some('}') => {
                text.push('}');
                i += 2;
            }
            '}' => return Err(Diagnostic::new(at, Problem::BadHole)),
            '{' => {
                let Some(close) = chars[i..].iter().position(|x| x.0 == '}') else {
                    return Err(Diagnostic::new(at, Problem::BadHole));
                };
                let inner: String = chars[i + 1..i + close].iter().map(|x| x.0).collect();
                let (var, format) = match inner.split_once(':') {
                    None => (inner.as_str(), HoleFormat::Default),
                    Some((v, "plain")) => (v, HoleFormat::Plain),
                    Some((_, f)) => {
                        return Err(Diagnostic::new(
                            at,
                            Problem::UnknownHoleFormat(f.to_string()),
                        ))
                    }
                };
                let ident = var
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_alphabetic() || c == '_')
                    && var.chars().all(|c| c.is_alphanumeric() || c == '_');
                if !ident {
                    return Err(Diagnostic::new(at, Problem::BadHole));
                }
                if !text.is_empty() {
                    parts.push(Part::Text(std::mem::take(&mut text)));
                }
                let vpos = chars.get(i + 1).map_or(at, |x| x.1);
                parts.push(Part::Hole {
                    var: Name {
                        text: var.to_string(),
                        pos: vpos,
                    },
                    format,
                });
                i += close + 1;
            }
            _ => {
                text.push(c);
                i += 1;
            }
        }
    }
    if !text.is_empty() || parts.is_empty() {
        parts.push(Part::Text(text));
    }
    Ok(Template { parts, pos })
}
