//! Arithmetic expressions over named constants, as written in model files.
//!
//! Model files let a number be written as an expression, so that published values can be
//! copied as published: `atan2(374.261, 935)`, `-pi/2 - beta1 - beta2`, `45 * deg`,
//! `0.041 + lc3/2`, `L1^2`. [`Expr::parse`] turns the text into a small syntax tree once,
//! [`Expr::identifiers`] tells which user constants it needs (to order constant definitions
//! and detect cycles) and [`Expr::eval`] computes its value.
//!
//! # Grammar
//!
//! ```text
//! sum     = product (("+" | "-") product)*
//! product = unary (("*" | "/") unary)*
//! unary   = ("+" | "-") unary | power
//! power   = primary ("^" unary)?          right associative: 2^3^2 = 2^9
//! primary = number | name | name "(" [sum ("," sum)*] ")" | "(" sum ")"
//! number  = like 12, 1.5, .5, 1e-3, 2.5E+4
//! name    = (ASCII letter | "_") (ASCII letter | digit | "_")*
//! ```
//!
//! `^` binds tighter than a unary minus on its left (`-2^2 = -4`) and its exponent may carry
//! its own sign (`2^-1 = 0.5`). Whitespace may appear between any two tokens.
//!
//! Built-in constants are `pi`, `tau`, `e` and `deg` (= pi/180, so `45*deg` is 45 degrees in
//! radians). Functions are `sin cos tan asin acos atan sqrt abs exp ln log10 deg2rad rad2deg`
//! of one argument and `atan2(y, x) min max hypot` of two. Every function, operator and
//! constant value must give a finite number, else evaluation fails naming the culprit.

use std::f64::consts::{E, PI, TAU};

/// Most tokens one expression may have; bounds the depth of left-associative chains.
const MAX_TOKENS: usize = 1000;

/// Deepest nesting of parentheses, calls, signs and exponents; bounds the parser's recursion.
const MAX_DEPTH: usize = 64;

/// What may start an operand, for error messages.
const OPERAND: &str = "a number, a name, `(` or `-`";

/// Built-in constants; they take precedence over user constants.
const CONSTANTS: [(&str, f64); 4] = [("pi", PI), ("tau", TAU), ("e", E), ("deg", PI / 180.0)];

/// A named function; equality compares names only (function pointers have no stable identity).
#[derive(Debug, Clone, Copy)]
struct Func<F> {
    name: &'static str,
    f: F,
}

impl<F> PartialEq for Func<F> {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

type Func1 = Func<fn(f64) -> f64>;
type Func2 = Func<fn(f64, f64) -> f64>;

const fn func<F>(name: &'static str, f: F) -> Func<F> {
    Func { name, f }
}

const UNARY: [Func1; 13] = [
    func("sin", f64::sin),
    func("cos", f64::cos),
    func("tan", f64::tan),
    func("asin", f64::asin),
    func("acos", f64::acos),
    func("atan", f64::atan),
    func("sqrt", f64::sqrt),
    func("abs", f64::abs),
    func("exp", f64::exp),
    func("ln", f64::ln),
    func("log10", f64::log10),
    func("deg2rad", f64::to_radians),
    func("rad2deg", f64::to_degrees),
];

const BINARY: [Func2; 4] =
    [func("atan2", f64::atan2), func("min", f64::min), func("max", f64::max), func("hypot", f64::hypot)];

/// Whether `name` is a built-in constant (`pi`, `tau`, `e`, `deg`) or a function name.
///
/// Built-ins take precedence over user constants, so a caller should reject user constants
/// whose name satisfies this.
pub fn is_builtin(name: &str) -> bool {
    CONSTANTS.iter().any(|(n, _)| *n == name)
        || UNARY.iter().any(|f| f.name == name)
        || BINARY.iter().any(|f| f.name == name)
}

fn known_functions() -> String {
    let names: Vec<&str> = UNARY.iter().map(|f| f.name).chain(BINARY.iter().map(|f| f.name)).collect();
    names.join(", ")
}

/// Why an expression could not be parsed or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExprError {
    /// The input is empty or only whitespace.
    #[error("empty expression")]
    Empty,
    /// A character that starts no token.
    #[error("unexpected character `{found}` at column {column}")]
    UnexpectedChar {
        /// Byte column of the character.
        column: usize,
        /// The character.
        found: char,
    },
    /// A number lexeme that is malformed (`1..2`, `1e`) or not finite (`1e999`).
    #[error("invalid number `{lexeme}` at column {column}")]
    InvalidNumber {
        /// Byte column where the number starts.
        column: usize,
        /// The offending text.
        lexeme: String,
    },
    /// A token where something else was expected.
    #[error("unexpected `{token}` at column {column}, expected {expected}")]
    UnexpectedToken {
        /// Byte column of the token.
        column: usize,
        /// The token's text.
        token: String,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// The input ends where more was expected.
    #[error("unexpected end of input at column {column}, expected {expected}")]
    UnexpectedEnd {
        /// Byte column of the end (the input's length).
        column: usize,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A `(` that is never closed.
    #[error("unbalanced parentheses: `(` at column {column} is never closed")]
    UnclosedParen {
        /// Byte column of the `(`.
        column: usize,
    },
    /// A `)` without a matching `(`.
    #[error("unbalanced parentheses: `)` at column {column} has no matching `(`")]
    UnmatchedParen {
        /// Byte column of the `)`.
        column: usize,
    },
    /// A call of a function that does not exist.
    #[error("unknown function `{name}` at column {column} (known: {})", known_functions())]
    UnknownFunction {
        /// Byte column of the function name.
        column: usize,
        /// The name called.
        name: String,
    },
    /// A function called with the wrong number of arguments.
    #[error("wrong number of arguments to `{name}` at column {column}: expected {expected}, got {found}")]
    ArgCount {
        /// Byte column of the function name.
        column: usize,
        /// The function.
        name: String,
        /// How many arguments it takes.
        expected: usize,
        /// How many it was given.
        found: usize,
    },
    /// A name that is neither built in nor known to the lookup.
    #[error("undefined constant `{name}` at column {column}")]
    UndefinedConstant {
        /// Byte column of the name.
        column: usize,
        /// The name.
        name: String,
    },
    /// A function, operator or constant value that is NaN or infinite.
    #[error("non-finite result ({result}) from {operation} at column {column}")]
    NonFinite {
        /// Byte column of the function name, operator or constant.
        column: usize,
        /// What produced it, e.g. "function `sqrt`", "operator `/`" or "constant `x`".
        operation: String,
        /// `NaN`, `inf` or `-inf`.
        result: &'static str,
    },
    /// More than 1000 tokens.
    #[error("expression too long at column {column} (at most 1000 tokens)")]
    TooLong {
        /// Byte column of the first token over the limit.
        column: usize,
    },
    /// Parentheses, calls, signs and exponents nested more than 64 deep.
    #[error("expression nested too deeply at column {column} (at most 64 levels)")]
    TooDeep {
        /// Byte column of the first token over the limit.
        column: usize,
    },
}

impl ExprError {
    /// The 0-based byte column into the source where the problem is, if the error has one.
    pub fn column(&self) -> Option<usize> {
        match self {
            Self::Empty => None,
            Self::UnexpectedChar { column, .. }
            | Self::InvalidNumber { column, .. }
            | Self::UnexpectedToken { column, .. }
            | Self::UnexpectedEnd { column, .. }
            | Self::UnclosedParen { column }
            | Self::UnmatchedParen { column }
            | Self::UnknownFunction { column, .. }
            | Self::ArgCount { column, .. }
            | Self::UndefinedConstant { column, .. }
            | Self::NonFinite { column, .. }
            | Self::TooLong { column }
            | Self::TooDeep { column } => Some(*column),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinOp {
    fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Self::Add => a + b,
            Self::Sub => a - b,
            Self::Mul => a * b,
            Self::Div => a / b,
            Self::Pow => a.powf(b),
        }
    }

    fn symbol(self) -> char {
        match self {
            Self::Add => '+',
            Self::Sub => '-',
            Self::Mul => '*',
            Self::Div => '/',
            Self::Pow => '^',
        }
    }
}

/// Syntax tree; `col` is the byte column reported by evaluation errors.
#[derive(Debug, Clone, PartialEq)]
enum Node {
    Num(f64),
    Const(String, usize),
    Neg(Box<Node>),
    Bin(BinOp, usize, Box<[Node; 2]>),
    Call1(Func1, usize, Box<Node>),
    Call2(Func2, usize, Box<[Node; 2]>),
}

/// A parsed expression, ready to evaluate many times.
///
/// Equality is structural: the same tree from the same token positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    root: Node,
}

impl Expr {
    /// Parses `src`. Errors carry the byte column (0-based) into `src` where the problem is.
    ///
    /// Built-in constants are resolved here, so they are never passed to a lookup.
    pub fn parse(src: &str) -> Result<Expr, ExprError> {
        let mut p = Parser { src, pos: 0, count: 0, depth: 0, peeked: None };
        if p.peek()?.tok == Tok::End {
            return Err(ExprError::Empty);
        }
        let root = p.sum()?;
        let t = p.next()?;
        match t.tok {
            Tok::End => Ok(Expr { root }),
            Tok::RParen => Err(ExprError::UnmatchedParen { column: t.col }),
            _ => Err(unexpected(t, "an operator or end of input")),
        }
    }

    /// Names of the constants the expression refers to (not function names, not built-ins),
    /// each once, in order of first appearance.
    pub fn identifiers(&self) -> Vec<&str> {
        fn walk<'a>(node: &'a Node, out: &mut Vec<&'a str>) {
            match node {
                Node::Num(_) => {}
                Node::Const(name, _) if !out.contains(&name.as_str()) => out.push(name),
                Node::Const(..) => {}
                Node::Neg(n) | Node::Call1(_, _, n) => walk(n, out),
                Node::Bin(_, _, ab) | Node::Call2(_, _, ab) => ab.iter().for_each(|n| walk(n, out)),
            }
        }
        let mut out = Vec::new();
        walk(&self.root, &mut out);
        out
    }

    /// Evaluates with `lookup` resolving user constants.
    ///
    /// Built-ins (`pi`, `tau`, `e`, `deg`) take precedence and are never looked up; a user
    /// constant named like a built-in (see [`is_builtin`]) is an error the caller reports.
    /// Fails on an undefined constant and on any function, operator or constant value that
    /// is not finite.
    pub fn eval(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, ExprError> {
        eval(&self.root, lookup)
    }
}

fn eval(node: &Node, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, ExprError> {
    match node {
        Node::Num(v) => Ok(*v),
        Node::Const(name, col) => {
            let undefined = || ExprError::UndefinedConstant { column: *col, name: name.clone() };
            let v = lookup(name).ok_or_else(undefined)?;
            finite(v, *col, || format!("constant `{name}`"))
        }
        Node::Neg(n) => Ok(-eval(n, lookup)?),
        Node::Bin(op, col, ab) => {
            let [a, b] = &**ab;
            let v = op.apply(eval(a, lookup)?, eval(b, lookup)?);
            finite(v, *col, || format!("operator `{}`", op.symbol()))
        }
        Node::Call1(func, col, a) => {
            let v = (func.f)(eval(a, lookup)?);
            finite(v, *col, || format!("function `{}`", func.name))
        }
        Node::Call2(func, col, ab) => {
            let [a, b] = &**ab;
            let v = (func.f)(eval(a, lookup)?, eval(b, lookup)?);
            finite(v, *col, || format!("function `{}`", func.name))
        }
    }
}

fn finite(v: f64, column: usize, operation: impl FnOnce() -> String) -> Result<f64, ExprError> {
    if v.is_finite() {
        return Ok(v);
    }
    let result = if v.is_nan() {
        "NaN"
    } else if v > 0.0 {
        "inf"
    } else {
        "-inf"
    };
    let operation = operation();
    Err(ExprError::NonFinite { column, operation, result })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num(f64),
    Name,
    Op(BinOp),
    LParen,
    RParen,
    Comma,
    End,
}

#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    tok: Tok,
    col: usize,
    text: &'a str,
}

fn unexpected(t: Token, expected: &'static str) -> ExprError {
    match t.tok {
        Tok::End => ExprError::UnexpectedEnd { column: t.col, expected },
        _ => ExprError::UnexpectedToken { column: t.col, token: t.text.into(), expected },
    }
}

/// Length of the number lexeme at the start of `s`: digits and dots, then an optional
/// exponent. Malformed lexemes are taken whole so `str::parse` can reject them.
fn number_len(s: &str) -> usize {
    let b = s.as_bytes();
    let mut i = b.iter().take_while(|c| c.is_ascii_digit() || **c == b'.').count();
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        i += b.iter().skip(i).take_while(|c| c.is_ascii_digit()).count();
    }
    i
}

/// Recursive-descent parser pulling tokens lazily, so the first problem is the one reported.
struct Parser<'a> {
    src: &'a str,
    pos: usize,
    count: usize,
    depth: usize,
    peeked: Option<Token<'a>>,
}

type Parsed = Result<Node, ExprError>;

impl<'a> Parser<'a> {
    fn peek(&mut self) -> Result<Token<'a>, ExprError> {
        if let Some(t) = self.peeked {
            return Ok(t);
        }
        let t = self.lex()?;
        self.peeked = Some(t);
        Ok(t)
    }

    fn next(&mut self) -> Result<Token<'a>, ExprError> {
        let t = self.peek()?;
        self.peeked = None;
        Ok(t)
    }

    fn lex(&mut self) -> Result<Token<'a>, ExprError> {
        let rest = self.src[self.pos..].trim_start();
        let col = self.src.len() - rest.len();
        let Some(c) = rest.chars().next() else {
            return Ok(Token { tok: Tok::End, col, text: "" });
        };
        self.count += 1;
        if self.count > MAX_TOKENS {
            return Err(ExprError::TooLong { column: col });
        }
        let is_name = |c: char| c.is_ascii_alphanumeric() || c == '_';
        let len = match c {
            '0'..='9' | '.' => number_len(rest),
            _ if is_name(c) => rest.find(|c| !is_name(c)).unwrap_or(rest.len()),
            _ => c.len_utf8(),
        };
        let text = &rest[..len];
        let invalid = || ExprError::InvalidNumber { column: col, lexeme: text.into() };
        let tok = match c {
            '0'..='9' | '.' => {
                Tok::Num(text.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(invalid)?)
            }
            '+' => Tok::Op(BinOp::Add),
            '-' => Tok::Op(BinOp::Sub),
            '*' => Tok::Op(BinOp::Mul),
            '/' => Tok::Op(BinOp::Div),
            '^' => Tok::Op(BinOp::Pow),
            '(' => Tok::LParen,
            ')' => Tok::RParen,
            ',' => Tok::Comma,
            _ if is_name(c) => Tok::Name,
            _ => return Err(ExprError::UnexpectedChar { column: col, found: c }),
        };
        self.pos = col + len;
        Ok(Token { tok, col, text })
    }

    /// A left-associative chain of `operand`s joined by `ops`.
    fn chain(&mut self, ops: [BinOp; 2], operand: fn(&mut Self) -> Parsed) -> Parsed {
        let mut lhs = operand(self)?;
        loop {
            let t = self.peek()?;
            match t.tok {
                Tok::Op(op) if ops.contains(&op) => {
                    self.next()?;
                    let rhs = operand(self)?;
                    lhs = Node::Bin(op, t.col, Box::new([lhs, rhs]));
                }
                _ => return Ok(lhs),
            }
        }
    }

    fn sum(&mut self) -> Parsed {
        self.chain([BinOp::Add, BinOp::Sub], Self::product)
    }

    fn product(&mut self) -> Parsed {
        self.chain([BinOp::Mul, BinOp::Div], Self::unary)
    }

    /// Every nested operand passes through here, so this is where depth is counted.
    fn unary(&mut self) -> Parsed {
        let t = self.peek()?;
        if self.depth >= MAX_DEPTH {
            return Err(ExprError::TooDeep { column: t.col });
        }
        self.depth += 1;
        let node = self.signed(t);
        self.depth -= 1;
        node
    }

    fn signed(&mut self, t: Token<'a>) -> Parsed {
        match t.tok {
            Tok::Op(BinOp::Sub) => {
                self.next()?;
                Ok(Node::Neg(Box::new(self.unary()?)))
            }
            Tok::Op(BinOp::Add) => {
                self.next()?;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Parsed {
        let base = self.primary()?;
        let t = self.peek()?;
        if t.tok != Tok::Op(BinOp::Pow) {
            return Ok(base);
        }
        self.next()?;
        let exponent = self.unary()?;
        Ok(Node::Bin(BinOp::Pow, t.col, Box::new([base, exponent])))
    }

    fn primary(&mut self) -> Parsed {
        let t = self.next()?;
        match t.tok {
            Tok::Num(v) => Ok(Node::Num(v)),
            Tok::Name => self.name(t),
            Tok::LParen => {
                let inner = self.sum()?;
                let close = self.next()?;
                match close.tok {
                    Tok::RParen => Ok(inner),
                    Tok::End => Err(ExprError::UnclosedParen { column: t.col }),
                    _ => Err(unexpected(close, "an operator or `)`")),
                }
            }
            _ => Err(unexpected(t, OPERAND)),
        }
    }

    /// A constant or, when followed by `(`, a function call.
    fn name(&mut self, t: Token<'a>) -> Parsed {
        let (name, column) = (t.text, t.col);
        let open = self.peek()?;
        if open.tok != Tok::LParen {
            if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| *n == name) {
                return Ok(Node::Num(*v));
            }
            if is_builtin(name) {
                return Err(unexpected(open, "`(` after a function name"));
            }
            return Ok(Node::Const(name.into(), column));
        }
        let unknown = || ExprError::UnknownFunction { column, name: name.into() };
        if !is_builtin(name) || CONSTANTS.iter().any(|(n, _)| *n == name) {
            return Err(unknown());
        }
        self.next()?;
        let args = self.args(open.col)?;
        let found = args.len();
        let count = |expected| ExprError::ArgCount { column, name: name.into(), expected, found };
        if let Some(&func) = UNARY.iter().find(|f| f.name == name) {
            let [arg] = <[Node; 1]>::try_from(args).map_err(|_| count(1))?;
            return Ok(Node::Call1(func, column, Box::new(arg)));
        }
        let func = *BINARY.iter().find(|f| f.name == name).ok_or_else(unknown)?;
        let args = Box::new(<[Node; 2]>::try_from(args).map_err(|_| count(2))?);
        Ok(Node::Call2(func, column, args))
    }

    /// Comma-separated arguments after the `(` at column `open`, through the closing `)`.
    fn args(&mut self, open: usize) -> Result<Vec<Node>, ExprError> {
        let mut args = Vec::new();
        if self.peek()?.tok == Tok::RParen {
            self.next()?;
            return Ok(args);
        }
        loop {
            args.push(self.sum()?);
            let t = self.next()?;
            match t.tok {
                Tok::Comma => {}
                Tok::RParen => return Ok(args),
                Tok::End => return Err(ExprError::UnclosedParen { column: open }),
                _ => return Err(unexpected(t, "an operator, `,` or `)`")),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ExprError as X;

    fn ev(src: &str) -> f64 {
        Expr::parse(src).unwrap().eval(&|_| None).unwrap()
    }

    /// The parse error, else the evaluation error with no user constants.
    fn err(src: &str) -> ExprError {
        Expr::parse(src).and_then(|e| e.eval(&|_| None)).unwrap_err()
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("1 - 2 - 3", -4.0),
            ("2^3^2", 512.0),
            ("-2^2", -4.0),
            ("2*3+4", 10.0),
            ("2 + 3 * 4", 14.0),
            ("(2 + 3) * 4", 20.0),
            ("8 / 4 / 2", 1.0),
            ("2^-1", 0.5),
            ("2 * -3^2", -18.0),
            ("+-+3", -3.0),
            ("1 - -1", 2.0),
        ];
        for (src, want) in cases {
            assert_eq!(ev(src), want, "{src}");
        }
    }

    #[test]
    fn numbers_and_whitespace() {
        let cases = [("12", 12.0), ("1.5", 1.5), (".5", 0.5), ("1e-3", 1e-3), ("2.5E+4", 2.5e4)];
        for (src, want) in cases {
            assert_eq!(ev(src), want, "{src}");
        }
        assert_eq!(ev(" \t( 1+\n2 ) * atan2 ( 1 ,2 ) "), 3.0 * 1f64.atan2(2.0));
    }

    #[test]
    fn functions_match_std() {
        let x = 0.3f64;
        let cases = [
            ("sin(0.3)", x.sin()),
            ("cos(0.3)", x.cos()),
            ("tan(0.3)", x.tan()),
            ("asin(0.3)", x.asin()),
            ("acos(0.3)", x.acos()),
            ("atan(0.3)", x.atan()),
            ("sqrt(0.3)", x.sqrt()),
            ("abs(-0.3)", (-x).abs()),
            ("exp(0.3)", x.exp()),
            ("ln(0.3)", x.ln()),
            ("log10(0.3)", x.log10()),
            ("deg2rad(0.3)", x.to_radians()),
            ("rad2deg(0.3)", x.to_degrees()),
            ("atan2(374.261, 935)", 374.261f64.atan2(935.0)),
            ("min(2, -1)", -1.0),
            ("max(2, -1)", 2.0),
            ("hypot(3, 0.3)", 3f64.hypot(x)),
        ];
        assert_eq!(cases.len(), UNARY.len() + BINARY.len());
        for (src, want) in cases {
            assert_eq!(ev(src), want, "{src}");
        }
    }

    #[test]
    fn builtins() {
        assert_eq!((ev("pi"), ev("tau"), ev("e")), (PI, TAU, E));
        let quarter = ev("45*deg");
        assert!((quarter - PI / 4.0).abs() <= 1e-15 * (PI / 4.0), "{quarter}");
        assert!(["pi", "tau", "e", "deg", "sin", "atan2", "rad2deg"].map(is_builtin) == [true; 7]);
        assert!(!is_builtin("beta1") && !is_builtin("Pi") && !is_builtin(""));
        // Built-ins take precedence over the lookup and are not identifiers.
        let e = Expr::parse("pi + x").unwrap();
        assert_eq!(e.identifiers(), ["x"]);
        assert_eq!(e.eval(&|_| Some(1.0)), Ok(PI + 1.0));
    }

    #[test]
    fn identifiers_and_lookup() {
        let e = Expr::parse("-pi/2 - beta1 - beta2 + 0*atan2(beta1, L1^2) + _x9").unwrap();
        assert_eq!(e.identifiers(), ["beta1", "beta2", "L1", "_x9"]);
        let lookup = |n: &str| match n {
            "beta1" => Some(0.25),
            "beta2" => Some(0.5),
            "L1" => Some(3.0),
            _ => None,
        };
        let undefined = e.eval(&lookup).unwrap_err();
        assert_eq!(undefined.to_string(), "undefined constant `_x9` at column 47");
        let lookup = |n: &str| lookup(n).or(Some(1.0));
        let want = -PI / 2.0 - 0.25 - 0.5 + 0.0 * 0.25f64.atan2(9.0) + 1.0;
        assert_eq!(e.eval(&lookup), Ok(want));
        assert_eq!(e.eval(&lookup), Ok(want), "evaluates again");
        assert!(Expr::parse("sin(1) + 2").unwrap().identifiers().is_empty());
    }

    #[test]
    fn errors_and_columns() {
        let cases = [
            ("", "Empty"),
            (" ", "Empty"),
            ("1 +", "UnexpectedEnd { column: 3,"),
            ("sin", "UnexpectedEnd { column: 3,"),
            ("1 * )", "UnexpectedToken { column: 4,"),
            ("1 2", "UnexpectedToken { column: 2,"),
            ("min(1 2)", "UnexpectedToken { column: 6,"),
            ("sin + 1", "UnexpectedToken { column: 4,"),
            ("(1", "UnclosedParen { column: 0 }"),
            ("2 * atan2(1, (2)", "UnclosedParen { column: 9 }"),
            ("1)", "UnmatchedParen { column: 1 }"),
            ("foo(1)", "UnknownFunction { column: 0,"),
            ("1 + pi(1)", "UnknownFunction { column: 4,"),
            ("atan2(1)", "ArgCount { column: 0,"),
            ("sin()", "ArgCount { column: 0,"),
            ("2*sin(1, 2)", "ArgCount { column: 2,"),
            ("x + 1", "UndefinedConstant { column: 0,"),
            ("1..2", "InvalidNumber { column: 0,"),
            ("1.2.3", "InvalidNumber { column: 0,"),
            ("2 * 1e", "InvalidNumber { column: 4,"),
            ("1e999", "InvalidNumber { column: 0,"),
            ("$", "UnexpectedChar { column: 0,"),
            ("1 + é", "UnexpectedChar { column: 4,"),
            ("1/0", "NonFinite { column: 1,"),
            ("-1/0", "NonFinite { column: 2,"),
            ("1e300*1e300", "NonFinite { column: 5,"),
            ("sqrt(-1)", "NonFinite { column: 0,"),
            ("1+acos(2)", "NonFinite { column: 2,"),
        ];
        for (src, debug) in cases {
            let e = err(src);
            assert!(format!("{e:?}").starts_with(debug), "{src}: {e:?}");
            assert_eq!(e.column().is_some(), !src.trim().is_empty(), "{src}");
        }
    }

    /// `source | message` per line.
    const MESSAGES: &str = "
        x + 1 | undefined constant `x` at column 0
        1 + | unexpected end of input at column 3, expected a number, a name, `(` or `-`
        1 2 | unexpected `2` at column 2, expected an operator or end of input
        min(1 2) | unexpected `2` at column 6, expected an operator, `,` or `)`
        sin | unexpected end of input at column 3, expected `(` after a function name
        (1 | unbalanced parentheses: `(` at column 0 is never closed
        1) | unbalanced parentheses: `)` at column 1 has no matching `(`
        atan2(1) | wrong number of arguments to `atan2` at column 0: expected 2, got 1
        sqrt(-1) | non-finite result (NaN) from function `sqrt` at column 0
        1+acos(2) | non-finite result (NaN) from function `acos` at column 2
        1/0 | non-finite result (inf) from operator `/` at column 1
        -1/0 | non-finite result (-inf) from operator `/` at column 2
        1..2 | invalid number `1..2` at column 0
        2 * 1e | invalid number `1e` at column 4
        $ | unexpected character `$` at column 0
        1 + é | unexpected character `é` at column 4
        | empty expression";

    #[test]
    fn messages() {
        for line in MESSAGES.lines().map(str::trim).filter(|l| !l.is_empty()) {
            let (src, msg) = line.split_once('|').unwrap();
            assert_eq!(err(src.trim()).to_string(), msg.trim(), "{src}");
        }
        let msg = err("foo(1)").to_string();
        assert!(msg.starts_with("unknown function `foo` at column 0 (known: sin, cos,"));
        assert!(msg.ends_with("rad2deg, atan2, min, max, hypot)"), "{msg}");
        let nan = Expr::parse("2 * y").unwrap().eval(&|_| Some(f64::NAN));
        let msg = "non-finite result (NaN) from constant `y` at column 4";
        assert_eq!(nan.unwrap_err().to_string(), msg);
    }

    #[test]
    fn limits() {
        let nest = |n| format!("{}1{}", "sin(".repeat(n), ")".repeat(n));
        assert!(ev(&nest(63)).is_finite());
        assert_eq!(err(&nest(64)), X::TooDeep { column: 256 });
        assert_eq!(err(&"(".repeat(100)), X::TooDeep { column: 64 });
        assert_eq!(err(&format!("{}2", "2^".repeat(64))), X::TooDeep { column: 128 });
        assert_eq!(ev(&format!("{}1{}", "(-".repeat(31), ")".repeat(31))), -1.0);
        assert_eq!(ev(&vec!["1"; 500].join("+")), 500.0);
        assert_eq!(err(&vec!["1"; 501].join("+")), X::TooLong { column: 1000 });
    }
}
