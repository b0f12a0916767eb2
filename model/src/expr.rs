//! The parameter-expression language of spec values.
//!
//! A string where a number is expected holds an expression: numbers (`0.5`, `2e-3`),
//! parameter names, `+ - * / ^` (`^` binds tightest and is right-associative; unary minus
//! binds looser than `^`, so `-2^2` is −4), parentheses, the functions `sqrt`, `sin`, `cos`,
//! `tan`, `atan`, `abs`, `atan2(y, x)` and the constant `pi`.
//!
//! [`parse`] is a recursive-descent parser with a nesting limit ([`MAX_DEPTH`]); it compiles
//! to postfix code, so evaluating and dropping an expression never recurse. Every error
//! carries a byte span inside the expression text; the caller maps it into the file.

use crate::diagnostic::Span;

/// Deepest nesting of parentheses, unary operators, powers and calls an expression may have.
pub(crate) const MAX_DEPTH: usize = 64;

/// A built-in function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Func {
    Sqrt,
    Sin,
    Cos,
    Tan,
    Atan,
    Atan2,
    Abs,
}

/// Names of the built-in functions, for hints.
const FUNCTIONS: [&str; 7] = ["sqrt", "sin", "cos", "tan", "atan", "atan2", "abs"];

impl Func {
    fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "sqrt" => Func::Sqrt,
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "atan" => Func::Atan,
            "atan2" => Func::Atan2,
            "abs" => Func::Abs,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            Func::Sqrt => "sqrt",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Atan => "atan",
            Func::Atan2 => "atan2",
            Func::Abs => "abs",
        }
    }

    fn arity(self) -> usize {
        if self == Func::Atan2 { 2 } else { 1 }
    }
}

/// Whether `name` is reserved by the expression language (a function or a constant), and so
/// cannot name a parameter.
pub(crate) fn is_reserved(name: &str) -> bool {
    name == "pi" || Func::from_name(name).is_some()
}

/// Whether `name` is an identifier of the expression language: `[A-Za-z_][A-Za-z0-9_]*`.
pub(crate) fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// One instruction of the postfix code.
#[derive(Debug, Clone, PartialEq)]
enum Op {
    Num(f64),
    Var(String),
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Call(Func),
}

/// A parsed expression.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Expr {
    /// Postfix code; each instruction with the span of the sub-expression it computes.
    ops: Vec<(Op, Span)>,
}

/// A problem in an expression, with its span inside the expression text.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ExprError {
    /// Where, in bytes of the expression text.
    pub(crate) span: Span,
    /// What is wrong.
    pub(crate) message: String,
    /// How to fix it.
    pub(crate) hint: Option<String>,
}

fn error(span: Span, message: impl Into<String>) -> ExprError {
    ExprError {
        span,
        message: message.into(),
        hint: None,
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
    End,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Num(x) => format!("the number `{x}`"),
            Tok::Ident(n) => format!("the name `{n}`"),
            Tok::Plus => "`+`".into(),
            Tok::Minus => "`-`".into(),
            Tok::Star => "`*`".into(),
            Tok::Slash => "`/`".into(),
            Tok::Caret => "`^`".into(),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::Comma => "`,`".into(),
            Tok::End => "the end of the expression".into(),
        }
    }
}

fn lex(text: &str) -> Result<Vec<(Tok, Span)>, ExprError> {
    let bytes = text.as_bytes();
    let mut toks = Vec::new();
    let mut i = 0;
    // The byte at `i` satisfies `test` (false past the end).
    let at = |i: usize, test: fn(u8) -> bool| bytes.get(i).copied().is_some_and(test);
    while let Some(&c) = bytes.get(i) {
        let start = i;
        let single = match c {
            b' ' | b'\t' | b'\n' | b'\r' => {
                i += 1;
                continue;
            }
            b'+' => Some(Tok::Plus),
            b'-' => Some(Tok::Minus),
            b'*' => Some(Tok::Star),
            b'/' => Some(Tok::Slash),
            b'^' => Some(Tok::Caret),
            b'(' => Some(Tok::LParen),
            b')' => Some(Tok::RParen),
            b',' => Some(Tok::Comma),
            _ => None,
        };
        if let Some(tok) = single {
            toks.push((tok, start..start + 1));
            i += 1;
        } else if c.is_ascii_digit() || c == b'.' {
            while at(i, |b| b.is_ascii_digit() || b == b'.') {
                i += 1;
            }
            if at(i, |b| b == b'e' || b == b'E') {
                i += 1;
                if at(i, |b| b == b'+' || b == b'-') {
                    i += 1;
                }
                while at(i, |b| b.is_ascii_digit()) {
                    i += 1;
                }
            }
            // Letters glued to a number (`2pi`) are a malformed number, not an implicit product.
            while at(i, |b| b.is_ascii_alphanumeric() || b == b'_') {
                i += 1;
            }
            // Every byte of start..i is ASCII, so both ends are char boundaries.
            let literal = text.get(start..i).unwrap_or_default();
            let value: f64 = literal.parse().map_err(|_| ExprError {
                span: start..i,
                message: format!("malformed number `{literal}`"),
                hint: Some(
                    "write numbers like `2`, `0.5` or `1.5e-3`; write products with `*`".into(),
                ),
            })?;
            if !value.is_finite() {
                return Err(error(start..i, format!("number `{literal}` is too large")));
            }
            toks.push((Tok::Num(value), start..i));
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while at(i, |b| b.is_ascii_alphanumeric() || b == b'_') {
                i += 1;
            }
            let name = text.get(start..i).unwrap_or_default();
            toks.push((Tok::Ident(name.to_string()), start..i));
        } else {
            // `start` is a char boundary: every byte consumed so far was ASCII.
            let ch = text
                .get(start..)
                .and_then(|t| t.chars().next())
                .unwrap_or('?');
            return Err(ExprError {
                span: start..start + ch.len_utf8(),
                message: format!("unexpected character `{ch}` in expression"),
                hint: Some(
                    "expressions use numbers, parameter names, + - * / ^, parentheses and \
                     the functions sqrt, sin, cos, tan, atan, atan2, abs"
                        .into(),
                ),
            });
        }
    }
    toks.push((Tok::End, text.len()..text.len()));
    Ok(toks)
}

struct Parser {
    toks: Vec<(Tok, Span)>,
    pos: usize,
    ops: Vec<(Op, Span)>,
    depth: usize,
}

impl Parser {
    fn peek(&self) -> &(Tok, Span) {
        // The token list always ends with `End`, and `pos` never moves past it.
        const END: &(Tok, Span) = &(Tok::End, 0..0);
        self.toks.get(self.pos).or(self.toks.last()).unwrap_or(END)
    }

    fn advance(&mut self) -> (Tok, Span) {
        let tok = self.peek().clone();
        if self.pos < self.toks.len() - 1 {
            self.pos += 1;
        }
        tok
    }

    /// One level deeper, at the token `at` that opens it.
    fn enter(&mut self, at: &Span) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(error(
                at.clone(),
                format!("expression is nested too deeply (more than {MAX_DEPTH} levels)"),
            ));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn expr(&mut self) -> Result<Span, ExprError> {
        let mut lhs = self.term()?;
        loop {
            let op = match self.peek().0 {
                Tok::Plus => Op::Add,
                Tok::Minus => Op::Sub,
                _ => return Ok(lhs),
            };
            self.advance();
            let rhs = self.term()?;
            lhs = lhs.start..rhs.end;
            self.ops.push((op, lhs.clone()));
        }
    }

    fn term(&mut self) -> Result<Span, ExprError> {
        let mut lhs = self.unary()?;
        loop {
            let op = match self.peek().0 {
                Tok::Star => Op::Mul,
                Tok::Slash => Op::Div,
                _ => return Ok(lhs),
            };
            self.advance();
            let rhs = self.unary()?;
            lhs = lhs.start..rhs.end;
            self.ops.push((op, lhs.clone()));
        }
    }

    fn unary(&mut self) -> Result<Span, ExprError> {
        match self.peek().0 {
            Tok::Minus | Tok::Plus => {
                let (tok, span) = self.advance();
                self.enter(&span)?;
                let inner = self.unary()?;
                self.leave();
                let whole = span.start..inner.end;
                if tok == Tok::Minus {
                    self.ops.push((Op::Neg, whole.clone()));
                }
                Ok(whole)
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Span, ExprError> {
        let base = self.primary()?;
        if self.peek().0 != Tok::Caret {
            return Ok(base);
        }
        let (_, caret) = self.advance();
        self.enter(&caret)?;
        let exponent = self.unary()?;
        self.leave();
        let whole = base.start..exponent.end;
        self.ops.push((Op::Pow, whole.clone()));
        Ok(whole)
    }

    fn expect_close(&mut self, open: &Span) -> Result<Span, ExprError> {
        let (tok, span) = self.advance();
        if tok == Tok::RParen {
            Ok(span)
        } else {
            Err(ExprError {
                span,
                message: format!("expected `)`, found {}", tok.describe()),
                hint: Some(format!(
                    "the `(` at byte {} of the expression is not closed",
                    open.start
                )),
            })
        }
    }

    fn primary(&mut self) -> Result<Span, ExprError> {
        let (tok, span) = self.advance();
        match tok {
            Tok::Num(x) => {
                self.ops.push((Op::Num(x), span.clone()));
                Ok(span)
            }
            Tok::Ident(name) => {
                if self.peek().0 == Tok::LParen {
                    return self.call(name, span);
                }
                if name == "pi" {
                    self.ops.push((Op::Num(std::f64::consts::PI), span.clone()));
                } else if Func::from_name(&name).is_some() {
                    return Err(ExprError {
                        span,
                        message: format!("`{name}` is a function"),
                        hint: Some(format!("call it with parentheses: `{name}(...)`")),
                    });
                } else {
                    self.ops.push((Op::Var(name), span.clone()));
                }
                Ok(span)
            }
            Tok::LParen => {
                self.enter(&span)?;
                self.expr()?;
                self.leave();
                let close = self.expect_close(&span)?;
                Ok(span.start..close.end)
            }
            Tok::End => Err(error(
                span,
                "expression ends too early: expected a number, a name or `(`",
            )),
            other => Err(error(
                span,
                format!(
                    "expected a number, a name or `(`, found {}",
                    other.describe()
                ),
            )),
        }
    }

    fn call(&mut self, name: String, name_span: Span) -> Result<Span, ExprError> {
        let Some(func) = Func::from_name(&name) else {
            return Err(ExprError {
                span: name_span,
                message: format!("unknown function `{name}`"),
                hint: Some(format!("functions are: {}", FUNCTIONS.join(", "))),
            });
        };
        let (_, open) = self.advance();
        self.enter(&open)?;
        let mut args = 1;
        self.expr()?;
        while self.peek().0 == Tok::Comma {
            self.advance();
            self.expr()?;
            args += 1;
        }
        self.leave();
        let close = self.expect_close(&open)?;
        let whole = name_span.start..close.end;
        if args != func.arity() {
            let expected = func.arity();
            return Err(error(
                whole,
                format!(
                    "`{}` takes {expected} argument{}, found {args}",
                    func.name(),
                    if expected == 1 { "" } else { "s" }
                ),
            ));
        }
        self.ops.push((Op::Call(func), whole.clone()));
        Ok(whole)
    }
}

/// Parses an expression.
pub(crate) fn parse(text: &str) -> Result<Expr, ExprError> {
    let toks = lex(text)?;
    if toks.len() == 1 {
        return Err(ExprError {
            span: 0..text.len(),
            message: "empty expression".into(),
            hint: Some("write a number or an expression of parameters".into()),
        });
    }
    let mut parser = Parser {
        toks,
        pos: 0,
        ops: Vec::new(),
        depth: 0,
    };
    parser.expr()?;
    let (tok, span) = parser.advance();
    if tok != Tok::End {
        let message = if tok == Tok::RParen {
            "unmatched `)`".to_string()
        } else {
            format!(
                "expected an operator or the end of the expression, found {}",
                tok.describe()
            )
        };
        return Err(error(span, message));
    }
    Ok(Expr { ops: parser.ops })
}

impl Expr {
    /// The parameter names the expression uses, with their spans, in text order.
    pub(crate) fn names(&self) -> impl Iterator<Item = (&str, Span)> {
        let mut names: Vec<(&str, Span)> = self
            .ops
            .iter()
            .filter_map(|(op, span)| match op {
                Op::Var(n) => Some((n.as_str(), span.clone())),
                _ => None,
            })
            .collect();
        names.sort_by_key(|(_, s)| s.start);
        names.into_iter()
    }

    /// Evaluates the expression, looking parameters up with `lookup`. A non-finite
    /// intermediate value is an error at the sub-expression that produced it.
    pub(crate) fn eval(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, ExprError> {
        let mut stack: Vec<f64> = Vec::new();
        let malformed = |span: &Span| error(span.clone(), "internal error: malformed expression");
        for (op, span) in &self.ops {
            let mut pop = || stack.pop().ok_or_else(|| malformed(span));
            let (value, why): (f64, Option<String>) = match op {
                Op::Num(x) => (*x, None),
                Op::Var(name) => match lookup(name) {
                    Some(v) => (v, None),
                    None => return Err(error(span.clone(), format!("unknown parameter `{name}`"))),
                },
                Op::Neg => (-pop()?, None),
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow => {
                    let b = pop()?;
                    let a = pop()?;
                    match op {
                        Op::Add => (a + b, None),
                        Op::Sub => (a - b, None),
                        Op::Mul => (a * b, None),
                        Op::Div => (a / b, (b == 0.0).then(|| "division by zero".to_string())),
                        _ => {
                            let why = if a < 0.0 && b.fract() != 0.0 {
                                Some(format!(
                                    "a negative number ({a}) to a fractional power ({b}) is not real"
                                ))
                            } else if a == 0.0 && b < 0.0 {
                                Some(format!("zero to a negative power ({b})"))
                            } else {
                                None
                            };
                            (a.powf(b), why)
                        }
                    }
                }
                Op::Call(func) => {
                    let x = pop()?;
                    match func {
                        Func::Sqrt => (
                            x.sqrt(),
                            (x < 0.0).then(|| format!("square root of a negative number ({x})")),
                        ),
                        Func::Sin => (x.sin(), None),
                        Func::Cos => (x.cos(), None),
                        Func::Tan => (x.tan(), None),
                        Func::Atan => (x.atan(), None),
                        Func::Abs => (x.abs(), None),
                        Func::Atan2 => {
                            let y = pop()?;
                            (y.atan2(x), None)
                        }
                    }
                }
            };
            if !value.is_finite() {
                let message = why.unwrap_or_else(|| "value is not finite (overflow)".to_string());
                return Err(error(span.clone(), message));
            }
            stack.push(value);
        }
        match stack.as_slice() {
            [v] => Ok(*v),
            _ => Err(malformed(&(0..0))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(text: &str) -> Result<f64, ExprError> {
        parse(text)?.eval(&|n| match n {
            "a" => Some(2.0),
            "b" => Some(3.0),
            "zero" => Some(0.0),
            _ => None,
        })
    }

    fn close(text: &str, expected: f64) {
        let v = eval(text).unwrap_or_else(|e| panic!("{text}: {e:?}"));
        assert!(
            (v - expected).abs() < 1e-12,
            "{text} = {v}, expected {expected}"
        );
    }

    #[test]
    fn arithmetic() {
        close("1 + 2 * 3", 7.0);
        close("(1 + 2) * 3", 9.0);
        close("2^3^2", 512.0);
        close("-2^2", -4.0);
        close("2^-1", 0.5);
        close("a*b - b/a", 6.0 - 1.5);
        close("-(1 - a)*b", 3.0);
        close("8 - 3 - 2", 3.0);
        close("8 / 4 / 2", 1.0);
        close("--a", 2.0);
        close("+a", 2.0);
        close("1.5e-3 * 1000", 1.5);
        close(".5", 0.5);
    }

    #[test]
    fn functions() {
        close("sqrt(4)", 2.0);
        close("2*a/sqrt(3)", 4.0 / 3f64.sqrt());
        close("sin(pi/2) + cos(0) + tan(0)", 2.0);
        close("atan(1)*4", std::f64::consts::PI);
        close("atan2(1, 0)", std::f64::consts::FRAC_PI_2);
        close("abs(-a)", 2.0);
    }

    #[test]
    fn errors_have_spans() {
        let e = eval("a * (b + ").unwrap_err();
        assert_eq!(e.span, 9..9);
        let e = eval("a + c").unwrap_err();
        assert_eq!(
            (e.span, e.message.as_str()),
            (4..5, "unknown parameter `c`")
        );
        let e = eval("1 / zero").unwrap_err();
        assert_eq!((e.span, e.message.as_str()), (0..8, "division by zero"));
        let e = eval("sqrt(-1)").unwrap_err();
        assert_eq!(e.span, 0..8);
        let e = eval("a $ b").unwrap_err();
        assert_eq!(e.span, 2..3);
        let e = eval("a b").unwrap_err();
        assert_eq!(e.span, 2..3);
        let e = eval("(a))").unwrap_err();
        assert_eq!((e.span, e.message.as_str()), (3..4, "unmatched `)`"));
        let e = eval("atan2(1)").unwrap_err();
        assert!(e.message.contains("takes 2 arguments"), "{e:?}");
        let e = eval("foo(1)").unwrap_err();
        assert_eq!(e.message, "unknown function `foo`");
        let e = eval("sqrt").unwrap_err();
        assert_eq!(e.message, "`sqrt` is a function");
        let e = eval("2pi").unwrap_err();
        assert_eq!(e.message, "malformed number `2pi`");
        let e = eval("1e999").unwrap_err();
        assert!(e.message.contains("too large"));
        assert_eq!(eval("").unwrap_err().message, "empty expression");
        assert_eq!(eval("  ").unwrap_err().message, "empty expression");
        let e = eval("é").unwrap_err();
        assert_eq!(e.span, 0..2);
    }

    #[test]
    fn depth_is_limited() {
        let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
        let e = eval(&deep).unwrap_err();
        assert!(e.message.contains("nested too deeply"), "{e:?}");
        let ok = format!(
            "{}1{}",
            "(".repeat(MAX_DEPTH - 1),
            ")".repeat(MAX_DEPTH - 1)
        );
        close(&ok, 1.0);
        let e = eval(&"-".repeat(100_000)).unwrap_err();
        assert!(e.message.contains("nested too deeply"), "{e:?}");
        let e = eval(&"2^".repeat(100_000)).unwrap_err();
        assert!(e.message.contains("nested too deeply"), "{e:?}");
        // A long flat chain is not nesting: evaluated without recursion.
        let long = vec!["1"; 200_000].join("+");
        close(&long, 200_000.0);
    }

    #[test]
    fn names_in_order() {
        let e = parse("b*a + sin(a)").unwrap_or_else(|e| panic!("{e:?}"));
        let names: Vec<_> = e.names().map(|(n, _)| n.to_string()).collect();
        assert_eq!(names, ["b", "a", "a"]);
    }
}
