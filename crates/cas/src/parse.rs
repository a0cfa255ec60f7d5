//! The parser: reads conventional infix syntax, in particular everything the plain printer
//! ([`crate::to_plain`], `Display`) writes, back to the same expression.
//!
//! Grammar, loosest first: sums `a + b - c`; products `a*b/c`; unary `-a`, `+a`; powers
//! `a^b` or `a**b` (right-associative and tighter than unary minus, so `-x^2 = -(x^2)` and
//! `2^-1` is allowed); atoms: numbers, symbols, `pi`, `E`, `nan`, `inf`, parenthesized
//! expressions and calls `f(a, b)`. Derivatives of undefined functions are read in the form
//! the plain printer writes them: `Derivative(f(t), t, t)` and
//! `Subs(Derivative(f(_a1, _a2), _a1), (_a1, _a2,), (x, 2*t,))`.
//!
//! Everything is built through the canonical constructors, so the result is canonical.

use num_bigint::BigInt;

use crate::error::CasError;
use crate::function::FuncId;
use crate::number::Number;
use crate::store::{Expr, Node};

/// Nesting deeper than this is refused (a parse error, never a stack overflow).
const MAX_DEPTH: usize = 200;

/// Options of [`parse_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParseOptions {
    /// Read a call of an unregistered name, `f(t, x)`, as the undefined function
    /// [`Expr::undefined_function`] instead of failing with [`CasError::UnknownFunction`].
    pub allow_undefined_functions: bool,
}

/// Parses an expression; calls of unregistered functions are errors.
///
/// # Errors
/// [`CasError::Parse`] with the 1-based column of the offending character,
/// [`CasError::UnknownFunction`], [`CasError::Arity`], or [`CasError::DivisionByZero`] (with
/// the column of the `/` or `^`) for an exact division by zero.
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, parse};
/// let x = Expr::symbol("x");
/// assert_eq!(parse("-x^2 + sin(x)/2").unwrap(), -x.powi(2) + x.sin() / 2);
/// assert_eq!(parse(&(x.cos() * 3).to_string()).unwrap(), x.cos() * 3);
/// ```
pub fn parse(src: &str) -> Result<Expr, CasError> {
    parse_with(src, &ParseOptions::default())
}

/// Parses an expression with options.
///
/// # Errors
/// As [`parse`].
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, ParseOptions, parse_with};
/// let opts = ParseOptions { allow_undefined_functions: true };
/// let t = Expr::symbol("t");
/// assert_eq!(parse_with("u(t)", &opts).unwrap(), Expr::undefined_function("u", &[t]));
/// ```
pub fn parse_with(src: &str, opts: &ParseOptions) -> Result<Expr, CasError> {
    let tokens = lex(src)?;
    let end_col = src.chars().count() + 1;
    let mut p = Parser { tokens, pos: 0, depth: 0, opts: *opts, end_col };
    let e = p.expr()?;
    match p.tokens.get(p.pos) {
        None => Ok(e),
        Some(t) => Err(parse_error(t.col, format!("unexpected {}", t.tok.describe()))),
    }
}

impl std::str::FromStr for Expr {
    type Err = CasError;

    /// Same as [`parse`].
    fn from_str(s: &str) -> Result<Expr, CasError> {
        parse(s)
    }
}

fn parse_error(column: usize, message: impl Into<String>) -> CasError {
    CasError::Parse { column, message: message.into() }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Int(BigInt),
    Float(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Int(n) => format!("number `{n}`"),
            Tok::Float(x) => format!("number `{x:?}`"),
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Plus => "`+`".into(),
            Tok::Minus => "`-`".into(),
            Tok::Star => "`*`".into(),
            Tok::Slash => "`/`".into(),
            Tok::Caret => "`^`".into(),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::Comma => "`,`".into(),
        }
    }
}

struct Token {
    tok: Tok,
    /// 1-based column (in characters) of the token's first character.
    col: usize,
}

fn lex(src: &str) -> Result<Vec<Token>, CasError> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(&c) = chars.get(i) {
        let col = i + 1;
        let single = match c {
            '+' => Some(Tok::Plus),
            '-' => Some(Tok::Minus),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' => Some(Tok::LParen),
            ')' => Some(Tok::RParen),
            ',' => Some(Tok::Comma),
            _ => None,
        };
        if let Some(tok) = single {
            out.push(Token { tok, col });
            i += 1;
        } else if c == '*' {
            // `**` is a synonym of `^`.
            if chars.get(i + 1) == Some(&'*') {
                out.push(Token { tok: Tok::Caret, col });
                i += 2;
            } else {
                out.push(Token { tok: Tok::Star, col });
                i += 1;
            }
        } else if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let (tok, len) = lex_number(&chars[i..], col)?;
            out.push(Token { tok, col });
            i += len;
        } else if c.is_alphabetic() || c == '_' {
            let len = chars[i..].iter().take_while(|c| c.is_alphanumeric() || **c == '_').count();
            out.push(Token { tok: Tok::Ident(chars[i..i + len].iter().collect()), col });
            i += len;
        } else {
            return Err(parse_error(col, format!("unexpected character `{c}`")));
        }
    }
    Ok(out)
}

/// Reads `123`, `1.5`, `.5`, `2e10`, `1.5e-7`: integers exactly, the rest as `f64`.
fn lex_number(s: &[char], col: usize) -> Result<(Tok, usize), CasError> {
    let digits =
        |from: usize| s.get(from..).map_or(0, |t| t.iter().take_while(|c| c.is_ascii_digit()).count());
    let mut len = digits(0);
    let mut is_float = false;
    if s.get(len) == Some(&'.') {
        is_float = true;
        len += 1 + digits(len + 1);
    }
    if len == 1 && is_float {
        return Err(parse_error(col, "expected digits around `.`"));
    }
    if matches!(s.get(len), Some('e' | 'E')) {
        let sign = usize::from(matches!(s.get(len + 1), Some('+' | '-')));
        let exp_digits = digits(len + 1 + sign);
        // Without exponent digits (`2E`) the number ends before the letter.
        if exp_digits > 0 {
            is_float = true;
            len += 1 + sign + exp_digits;
        }
    }
    let text: String = s[..len].iter().collect();
    let tok = if is_float {
        Tok::Float(text.parse().map_err(|_| parse_error(col, format!("malformed number `{text}`")))?)
    } else {
        Tok::Int(text.parse().map_err(|_| parse_error(col, format!("malformed number `{text}`")))?)
    };
    Ok((tok, len))
}

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
    depth: usize,
    opts: ParseOptions,
    end_col: usize,
}

/// A derivative read from `Derivative(f(v1, …), w1, …)`: name, variables, orders.
struct DerivativeParts {
    name: String,
    vars: Vec<Expr>,
    orders: Vec<u32>,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.tokens.get(self.pos).map(|t| &t.tok)
    }

    /// Column of the next token (or one past the end).
    fn col(&self) -> usize {
        self.tokens.get(self.pos).map_or(self.end_col, |t| t.col)
    }

    fn next(&mut self) -> Result<(Tok, usize), CasError> {
        match self.tokens.get(self.pos) {
            Some(t) => {
                self.pos += 1;
                Ok((t.tok.clone(), t.col))
            }
            None => Err(parse_error(self.end_col, "unexpected end of input")),
        }
    }

    fn expect(&mut self, want: &Tok) -> Result<(), CasError> {
        match self.tokens.get(self.pos) {
            Some(t) if t.tok == *want => {
                self.pos += 1;
                Ok(())
            }
            Some(t) => {
                Err(parse_error(t.col, format!("expected {}, found {}", want.describe(), t.tok.describe())))
            }
            None => {
                Err(parse_error(self.end_col, format!("expected {}, found end of input", want.describe())))
            }
        }
    }

    fn ident(&mut self) -> Result<(String, usize), CasError> {
        match self.next()? {
            (Tok::Ident(s), col) => Ok((s, col)),
            (t, col) => Err(parse_error(col, format!("expected a name, found {}", t.describe()))),
        }
    }

    /// `term (('+' | '-') term)*`
    fn expr(&mut self) -> Result<Expr, CasError> {
        self.group().map(Group::into_expr)
    }

    /// A sum, or the factors of a lone product (kept apart so that a divisor `a/(2*(x + y))`
    /// can be inverted factor by factor, as the printer means it).
    fn group(&mut self) -> Result<Group, CasError> {
        let first = self.term_factors()?;
        if !matches!(self.peek(), Some(Tok::Plus | Tok::Minus)) {
            return Ok(Group::Product(first));
        }
        let mut terms = vec![(Number::ONE, Expr::mul_all(first))];
        loop {
            let sign = match self.peek() {
                Some(Tok::Plus) => Number::ONE,
                Some(Tok::Minus) => Number::MINUS_ONE,
                _ => break,
            };
            self.pos += 1;
            terms.push((sign, Expr::mul_all(self.term_factors()?)));
        }
        Ok(Group::Sum(Expr::linear_combination(terms)))
    }

    /// `sign* unary (('*' | '/') unary)*`, as the list of factors (divisors already inverted).
    fn term_factors(&mut self) -> Result<Vec<Expr>, CasError> {
        // A leading sign belongs to the whole product: `-(x + y)/z` is `-1·(x + y)·z⁻¹`, not
        // `(-x - y)·z⁻¹`, which is a different canonical form of the same value.
        let mut factors = Vec::new();
        let mut negative = false;
        loop {
            match self.peek() {
                Some(Tok::Minus) => negative = !negative,
                Some(Tok::Plus) => {}
                _ => break,
            }
            self.pos += 1;
        }
        // A signed literal is negated as a number, so that `-1.0` reads back as the float.
        let first = self.unary()?;
        match (negative, first.is_number()) {
            (true, true) => factors.push(negate(first)),
            (true, false) => factors.extend([Expr::int(-1), first]),
            (false, _) => factors.push(first),
        }
        loop {
            match self.peek() {
                Some(Tok::Star) => {
                    self.pos += 1;
                    factors.push(self.unary()?);
                }
                Some(Tok::Slash) => {
                    let col = self.col();
                    self.pos += 1;
                    let inverse = |e: Expr| e.try_pow(Expr::int(-1)).map_err(|err| at_column(err, col));
                    for d in self.divisor()? {
                        factors.push(inverse(d)?);
                    }
                }
                _ => break,
            }
        }
        Ok(factors)
    }

    /// What follows `/`: a parenthesized product gives its factors, anything else one factor.
    fn divisor(&mut self) -> Result<Vec<Expr>, CasError> {
        if self.peek() != Some(&Tok::LParen) {
            return Ok(vec![self.unary()?]);
        }
        self.enter()?;
        self.pos += 1;
        let g = self.group();
        self.depth -= 1;
        let g = g?;
        self.expect(&Tok::RParen)?;
        if self.peek() == Some(&Tok::Caret) {
            return Ok(vec![self.power_rest(g.into_expr())?]);
        }
        Ok(match g {
            Group::Product(fs) => fs,
            Group::Sum(e) => vec![e],
        })
    }

    fn enter(&mut self) -> Result<(), CasError> {
        if self.depth >= MAX_DEPTH {
            return Err(parse_error(self.col(), format!("nesting deeper than {MAX_DEPTH} levels")));
        }
        self.depth += 1;
        Ok(())
    }

    /// `('-' | '+') unary | power`; every recursion passes here, so the depth is checked here.
    fn unary(&mut self) -> Result<Expr, CasError> {
        self.enter()?;
        let r = match self.peek() {
            Some(Tok::Minus) => {
                self.pos += 1;
                self.unary().map(negate)
            }
            Some(Tok::Plus) => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        };
        self.depth -= 1;
        r
    }

    /// `atom ('^' unary)?`
    fn power(&mut self) -> Result<Expr, CasError> {
        let base = self.atom()?;
        self.power_rest(base)
    }

    /// `('^' unary)?` after a base.
    fn power_rest(&mut self, base: Expr) -> Result<Expr, CasError> {
        if self.peek() != Some(&Tok::Caret) {
            return Ok(base);
        }
        let col = self.col();
        self.pos += 1;
        let exp = self.unary()?;
        check_power_size(base, exp, col)?;
        base.try_pow(exp).map_err(|e| at_column(e, col))
    }

    fn atom(&mut self) -> Result<Expr, CasError> {
        match self.next()? {
            (Tok::Int(n), _) => Ok(Expr::num(Number::from_bigint(n))),
            (Tok::Float(x), _) => Ok(Expr::float(x)),
            (Tok::LParen, _) => {
                let e = self.expr()?;
                self.expect(&Tok::RParen)?;
                Ok(e)
            }
            (Tok::Ident(name), col) => {
                if self.peek() == Some(&Tok::LParen) {
                    return self.call(&name, col);
                }
                Ok(match name.as_str() {
                    "pi" => Expr::pi(),
                    "E" => Expr::e(),
                    "nan" => Expr::nan(),
                    "inf" => Expr::float(f64::INFINITY),
                    _ => Expr::symbol(&name),
                })
            }
            (t, col) => Err(parse_error(col, format!("unexpected {}", t.describe()))),
        }
    }

    /// `'(' [expr (',' expr)* [',']] ')'`; a trailing comma is allowed (tuples of `Subs`).
    fn list(&mut self) -> Result<Vec<Expr>, CasError> {
        self.expect(&Tok::LParen)?;
        let mut items = Vec::new();
        while self.peek() != Some(&Tok::RParen) {
            items.push(self.expr()?);
            if self.peek() == Some(&Tok::Comma) {
                self.pos += 1;
            } else {
                break;
            }
        }
        self.expect(&Tok::RParen)?;
        Ok(items)
    }

    fn call(&mut self, name: &str, col: usize) -> Result<Expr, CasError> {
        match name {
            "Derivative" => {
                let d = self.derivative_parts(col)?;
                return Ok(Expr::derivative_node(&d.name, &d.vars, &d.orders));
            }
            "Subs" => return self.subs(),
            _ => {}
        }
        let args = self.list()?;
        match FuncId::lookup(name) {
            Ok(id) => Expr::apply(id, &args),
            Err(CasError::UnknownFunction { .. }) if self.opts.allow_undefined_functions => {
                Ok(Expr::undefined_function(name, &args))
            }
            Err(e) => Err(e),
        }
    }

    /// `(f(v1, …), w1, w2, …)` after `Derivative`: the `vᵢ` are distinct symbols, every `wⱼ`
    /// is one of them. The name inside is always read as an undefined function.
    fn derivative_parts(&mut self, col: usize) -> Result<DerivativeParts, CasError> {
        self.expect(&Tok::LParen)?;
        let (name, _) = self.ident()?;
        let vars_col = self.col();
        let vars = self.list()?;
        for (i, v) in vars.iter().enumerate() {
            if v.as_symbol().is_none() || vars[..i].contains(v) {
                return Err(parse_error(vars_col, "Derivative needs a function of distinct symbols"));
            }
        }
        let mut orders = vec![0u32; vars.len()];
        while self.peek() == Some(&Tok::Comma) {
            self.pos += 1;
            let wcol = self.col();
            let w = self.expr()?;
            let slot = vars.iter().position(|v| *v == w).and_then(|i| orders.get_mut(i));
            match slot {
                Some(k) => *k = k.saturating_add(1),
                None => {
                    return Err(parse_error(wcol, format!("`{w}` is not an argument of `{name}`")));
                }
            }
        }
        self.expect(&Tok::RParen)?;
        if orders.iter().all(|&k| k == 0) {
            return Err(parse_error(col, "Derivative needs at least one variable"));
        }
        Ok(DerivativeParts { name, vars, orders })
    }

    /// `(Derivative(…), (u1, …,), (a1, …,))` after `Subs`: the derivative with each `uᵢ`
    /// replaced by `aᵢ` in its argument list.
    fn subs(&mut self) -> Result<Expr, CasError> {
        self.expect(&Tok::LParen)?;
        let (inner, inner_col) = self.ident()?;
        if inner != "Derivative" {
            return Err(parse_error(inner_col, "Subs is only supported around Derivative"));
        }
        let d = self.derivative_parts(inner_col)?;
        self.expect(&Tok::Comma)?;
        let olds_col = self.col();
        let olds = self.list()?;
        self.expect(&Tok::Comma)?;
        let news = self.list()?;
        if self.peek() == Some(&Tok::Comma) {
            self.pos += 1;
        }
        self.expect(&Tok::RParen)?;
        if olds.len() != news.len() || olds.iter().any(|o| o.as_symbol().is_none()) {
            return Err(parse_error(
                olds_col,
                "Subs needs a tuple of symbols and a tuple of values of the same length",
            ));
        }
        let args: Vec<Expr> = d
            .vars
            .iter()
            .map(|v| olds.iter().position(|o| o == v).and_then(|j| news.get(j).copied()).unwrap_or(*v))
            .collect();
        Ok(Expr::derivative_node(&d.name, &args, &d.orders))
    }
}

/// A parsed sum, or a product still split into its factors.
enum Group {
    Sum(Expr),
    Product(Vec<Expr>),
}

impl Group {
    fn into_expr(self) -> Expr {
        match self {
            Group::Sum(e) => e,
            Group::Product(fs) if fs.len() == 1 => fs[0],
            Group::Product(fs) => Expr::mul_all(fs),
        }
    }
}

/// Negation; a literal is negated as a number so that `-0.0` keeps its sign.
fn negate(e: Expr) -> Expr {
    match e.node() {
        Node::Num(n) => Expr::num(n.neg()),
        _ => -e,
    }
}

/// Exact powers larger than this many bits are refused rather than computed.
const MAX_POWER_BITS: u64 = 1 << 20;

/// Refuses `b^k` when folding it would compute an exact number of more than
/// [`MAX_POWER_BITS`] bits (`2^99999999999`, `(3*x)^10^9`): text must not be able to make the
/// parser run for hours.
fn check_power_size(base: Expr, exp: Expr, col: usize) -> Result<(), CasError> {
    let Some(k) = exp.as_number().filter(|n| n.is_exact() && n.is_integer()) else {
        return Ok(());
    };
    // Integer powers of `b^e`, `sqrt(b)` and `c·Π fᵢ` fold into powers of the number in `b`
    // or of `c`.
    let inner = match base.node() {
        Node::Pow(b, _) => *b,
        Node::Func(id, args) if id.name() == "sqrt" => args.first().copied().unwrap_or(base),
        _ => base,
    };
    let Some((num, den)) = inner.as_coeff_term().0.numer_denom() else {
        return Ok(());
    };
    if num.magnitude() <= &1u32.into() && den == 1.into() {
        return Ok(());
    }
    let k_bits = k.numer_denom().map_or(0, |(n, _)| n.magnitude().bits());
    let base_bits = num.bits() + den.bits();
    // |k| has k_bits bits, so |k| ≥ 2^(k_bits − 1).
    let too_large =
        k_bits > 40 || base_bits.saturating_mul(1u64 << k_bits.saturating_sub(1)) > MAX_POWER_BITS;
    if too_large {
        return Err(CasError::TooLarge {
            op: "parse",
            detail: format!("the exact power at column {col} is too large to compute"),
        });
    }
    Ok(())
}

/// Attaches the column of the operator to a division by zero.
fn at_column(e: CasError, col: usize) -> CasError {
    match e {
        CasError::DivisionByZero { .. } => CasError::DivisionByZero { column: Some(col) },
        other => other,
    }
}
